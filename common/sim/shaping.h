// The pieces of spec §3's shaped rewards that several tasks share: the
// reward factors h, q and m, the potential towards the target of turn round
// and guidance, and the bounds of a pbrs shaping term (what the replay
// accepts, common/sim/uav_env.h ValueBoundsOf).
//
// Thread-safety: pure functions.
#pragma once

#include "common/sim/dynamics.h"

namespace airdrop {

// Reward factors of spec §3, each in [0, 1].
double HeadingFactor(double delta_psi);                                              // h
double DistanceFactor(double range_before, double range_after, double step_length);  // q
double ManoeuvreFactor(double ns_over_max, double delta_psi);                        // m

// spec §3's pbrs potential towards the target (turn round and guidance),
// with the state's line of sight and its last overload ns:
//   w_h h(delta_psi) + w_m m(N_s / Ny_max, delta_psi) + w_d (1 - d_LOS / D_max),
// D_max = guidance_max_range_m.
double TargetPotential(const EnvParams& p, const LineOfSight& los, double ns);

// A closed range of values.
struct Interval {
  double lo = 0, hi = 0;
};

// Adds w x [lo, hi] (for either sign of w) to *sum.
void AddWeighted(double w, double lo, double hi, Interval* sum);

// The range of one step's pbrs shaping gamma Phi(s') - Phi(s), with Phi(s')
// = 0 at a terminal state and Phi built of w_h x [0, 1], w_m x [0, 1] and
// w_d x [1 - longest_path_m / D_max, 1], longest_path_m the longest
// distance the task's distance term measures.
Interval PbrsShapingBounds(const EnvParams& p, double longest_path_m);

}  // namespace airdrop
