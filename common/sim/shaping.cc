#include "common/sim/shaping.h"

#include <algorithm>
#include <cmath>

#include "common/sim/geometry.h"

namespace airdrop {

double HeadingFactor(double delta_psi) {  // Eq. 15, first term
  return std::clamp((kPi - std::abs(delta_psi)) / kPi, 0.0, 1.0);
}

double DistanceFactor(double range_before, double range_after, double step_length) {  // Eq. 16-17
  return std::clamp(((range_before - range_after) / step_length + 1.0) * 0.5, 0.0, 1.0);
}

double ManoeuvreFactor(double ns_over_max, double delta_psi) {
  // Eq. 15/16 second term, as spec §3 reads it: reward an overload
  // proportional to, and in the direction of, the heading error.
  return std::clamp(1.0 - std::abs(ns_over_max - delta_psi / kPi) * 0.5, 0.0, 1.0);
}

double TargetPotential(const EnvParams& p, const LineOfSight& los, double ns) {
  return p.w_heading * HeadingFactor(los.heading_error) +
         p.w_manoeuvre * ManoeuvreFactor(ns / p.ny_max, los.heading_error) +
         p.w_distance * (1.0 - los.range / p.guidance_max_range_m);
}

void AddWeighted(double w, double lo, double hi, Interval* sum) {
  sum->lo += std::min(w * lo, w * hi);
  sum->hi += std::max(w * lo, w * hi);
}

Interval PbrsShapingBounds(const EnvParams& p, double longest_path_m) {
  Interval phi;
  AddWeighted(p.w_heading, 0, 1, &phi);
  AddWeighted(p.w_manoeuvre, 0, 1, &phi);
  AddWeighted(p.w_distance, 1.0 - longest_path_m / p.guidance_max_range_m, 1, &phi);
  // gamma * phi' - phi, phi' = 0 at a terminal state.
  return {p.gamma * std::min(phi.lo, 0.0) - phi.hi, p.gamma * std::max(phi.hi, 0.0) - phi.lo};
}

}  // namespace airdrop
