// The guidance task (spec §2): fly to a target guidance_min_range_m to
// guidance_max_range_m away until within drop_radius_m of it. Observation
// (3 rows): d_LOS / D_max, delta_psi / pi, N_s / Ny_max (D_max =
// guidance_max_range_m, N_s the overload of the last step). Shaping: pbrs on
// TargetPotential (common/sim/shaping.h), or the paper's F = w_d q + w_m m
// (Eq. 16).
//
// Thread-safety: immutable (common/sim/task.h).
#pragma once

#include <string>
#include <vector>

#include "common/sim/task.h"

namespace airdrop {

class GuidanceTask final : public Task {
 public:
  config::Task id() const override { return config::GUIDANCE; }
  const char* name() const override { return "guidance"; }
  int HeadingErrorRow() const override { return 1; }

  void PlaceTarget(const EnvParams& p, Rng* rng, UavState* s) const override;
  bool IsWin(const UavState& s, const LineOfSight& los, const EnvParams& p) const override;

  bool HasRewardMode(config::RewardMode mode) const override;
  double Potential(const UavState& s, const LineOfSight& los, const EnvParams& p) const override;
  double PaperTerm(const LineOfSight& before, const LineOfSight& after, double step_length,
                   const EnvParams& p) const override;
  Interval ShapingBounds(const EnvParams& p) const override;

  TaskDefaults Defaults() const override;
  PaperFactors PaperShapingFactors() const override { return {.heading = false, .distance = true}; }
  void Validate(const config::RunConfig& cfg, std::vector<std::string>* problems) const override;

 protected:
  int RowCount(const EnvParams&) const override { return 3; }
  void WriteRows(const UavState& s, const LineOfSight& los, const EnvParams& p,
                 float* rows) const override;
  void AddRowBounds(const EnvParams& p, std::vector<Interval>* rows) const override;
};

}  // namespace airdrop
