// Plane geometry in the project's conventions (spec §1): x North, z East,
// azimuths from North clockwise towards East, in radians. Knows nothing of
// the UAV or its tasks.
//
// Thread-safety: pure functions.
#pragma once

namespace airdrop {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

// Wraps an angle into [0, 2pi).
double WrapTwoPi(double angle);
// Wraps an angle into (-pi, pi].
double WrapPi(double angle);
// Azimuth (from North = +x, clockwise towards East = +z) of the vector (dx, dz).
double Azimuth(double dx, double dz);

// Distance from (x, z) along azimuth `psi` to the edge of the square
// [0, size] x [0, size] (0 if outside).
double RayToBoundary(double x, double z, double psi, double size);

}  // namespace airdrop
