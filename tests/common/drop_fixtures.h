// Drop-task states shared by the drop tests.
#pragma once

#include <cmath>

#include "common/sim/uav_env.h"

namespace airdrop::testing_drop {

// The drop position in the middle of the airspace (50 km, 50 km) on run-in
// heading psi_run; the UAV `behind_m` before it on the run-in line (negative:
// past it) and `offset_m` to the right of the line, flying psi_run, in calm
// air.
inline UavState OnRunInLine(double behind_m, double offset_m, double psi_run) {
  UavState s;
  s.target_x = 50000;
  s.target_z = 50000;
  s.psi_run = psi_run;
  const double ux = std::cos(psi_run), uz = std::sin(psi_run);
  s.x = s.target_x - behind_m * ux - offset_m * uz;
  s.z = s.target_z - behind_m * uz + offset_m * ux;
  s.psi = psi_run;
  return s;
}

}  // namespace airdrop::testing_drop
