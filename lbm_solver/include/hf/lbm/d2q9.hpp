// The D2Q9 velocity set: directions, weights and opposites (lattice units, dx = dt = 1).
#pragma once
#include <array>
#include <cmath>

namespace hf::lbm::d2q9 {

inline constexpr int q = 9;
// Order: rest, the four axis directions counter-clockwise from +x, then the four diagonals.
inline constexpr std::array<int, q> ex{0, 1, 0, -1, 0, 1, -1, -1, 1};
inline constexpr std::array<int, q> ey{0, 0, 1, 0, -1, 1, 1, -1, -1};
inline constexpr std::array<int, q> opposite{0, 3, 4, 1, 2, 7, 8, 5, 6};
inline constexpr std::array<double, q> w{4.0 / 9,  1.0 / 9,  1.0 / 9,  1.0 / 9, 1.0 / 9,
                                         1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
// Lattice speed of sound squared, c_s^2 = 1/3.
inline constexpr double cs2 = 1.0 / 3.0;

// The lattice Mach number u / c_s of a speed in lattice units.
inline double mach_number(double speed) {
  return speed / std::sqrt(cs2);
}

// Equilibrium of direction a at density rho and velocity (ux, uy), second order in u.
template <typename T> constexpr T equilibrium(int a, T rho, T ux, T uy) {
  const T eu = T(ex[a]) * ux + T(ey[a]) * uy;
  const T uu = ux * ux + uy * uy;
  return T(w[a]) * rho * (T(1) + T(3) * eu + T(4.5) * eu * eu - T(1.5) * uu);
}

} // namespace hf::lbm::d2q9
