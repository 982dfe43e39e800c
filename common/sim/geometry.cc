#include "common/sim/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace airdrop {

double WrapTwoPi(double angle) {
  // Fast paths: in the simulation the angle is at most one turn out of range.
  if (angle >= 0.0 && angle < kTwoPi) return angle;
  if (angle < 0.0 && angle >= -kTwoPi) {
    const double a = angle + kTwoPi;
    return a < kTwoPi ? a : 0.0;
  }
  if (angle >= kTwoPi && angle < 2.0 * kTwoPi) return angle - kTwoPi;
  double a = std::fmod(angle, kTwoPi);
  if (a < 0) a += kTwoPi;
  if (a >= kTwoPi) a -= kTwoPi;  // fmod of a tiny negative can round to 2pi
  return a;
}

double WrapPi(double angle) {
  double a = (angle > -kTwoPi && angle < kTwoPi) ? angle : std::fmod(angle, kTwoPi);  // (-2pi, 2pi)
  if (a > kPi) a -= kTwoPi;
  if (a <= -kPi) a += kTwoPi;
  return a;
}

double Azimuth(double dx, double dz) { return WrapTwoPi(std::atan2(dz, dx)); }

double RayToBoundary(double x, double z, double psi, double size) {
  if (x < 0 || x > size || z < 0 || z > size) return 0.0;
  const double dx = std::cos(psi), dz = std::sin(psi);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (size - x) / dx);
  if (dx < -1e-12) t = std::min(t, -x / dx);
  if (dz > 1e-12) t = std::min(t, (size - z) / dz);
  if (dz < -1e-12) t = std::min(t, -z / dz);
  return t;
}

}  // namespace airdrop
