// The turn-round task (spec §2): turn until the heading points at a target
// at least turn_round_min_target_m away, within win_heading_rad. Observation
// (2 rows): delta_psi / pi, N_s / Ny_max (N_s the overload of the last step).
// Shaping: pbrs on TargetPotential (common/sim/shaping.h), or the paper's
// F = w_h h + w_m m (Eq. 15).
//
// Thread-safety: immutable (common/sim/task.h).
#pragma once

#include <string>
#include <vector>

#include "common/sim/task.h"

namespace airdrop {

class TurnRoundTask final : public Task {
 public:
  config::Task id() const override { return config::TURN_ROUND; }
  const char* name() const override { return "turn_round"; }
  int HeadingErrorRow() const override { return 0; }

  void PlaceTarget(const EnvParams& p, Rng* rng, UavState* s) const override;
  bool IsWin(const UavState& s, const LineOfSight& los, const EnvParams& p) const override;

  bool HasRewardMode(config::RewardMode mode) const override;
  double Potential(const UavState& s, const LineOfSight& los, const EnvParams& p) const override;
  double PaperTerm(const LineOfSight& before, const LineOfSight& after, double step_length,
                   const EnvParams& p) const override;
  Interval ShapingBounds(const EnvParams& p) const override;

  TaskDefaults Defaults() const override;
  PaperFactors PaperShapingFactors() const override { return {.heading = true, .distance = false}; }
  void Validate(const config::RunConfig& cfg, std::vector<std::string>* problems) const override;

 protected:
  int RowCount(const EnvParams&) const override { return 2; }
  void WriteRows(const UavState& s, const LineOfSight& los, const EnvParams& p,
                 float* rows) const override;
  void AddRowBounds(const EnvParams& p, std::vector<Interval>* rows) const override;
};

}  // namespace airdrop
