// Side boundaries, written into the ghost ring before the bulk pull: periodic copies, halfway
// bounce-back walls (fixed or moving), velocity inlets and constant-pressure sides.
#include "hf/lbm/lattice.hpp"

#include <cstring>

namespace hf::lbm {

namespace {

struct SideGeometry {
  int nx, ny; // outward normal
};

SideGeometry side_normal(Side s) {
  switch (s) {
  case Side::Left:
    return {-1, 0};
  case Side::Right:
    return {1, 0};
  case Side::Bottom:
    return {0, -1};
  case Side::Top:
    return {0, 1};
  }
  return {0, 0};
}

} // namespace

template <typename T> void Lattice<T>::apply_periodic() {
  using namespace d2q9;
  if (periodic_x()) {
    for (int a = 1; a < q; ++a) {
      T* fa = f(a);
      // Only the directions that enter the domain through a ghost are read from it.
      for (int j = 0; j < ny_; ++j) {
        if (ex[a] == 1) fa[index(-1, j)] = fa[index(nx_ - 1, j)];
        if (ex[a] == -1) fa[index(nx_, j)] = fa[index(0, j)];
      }
    }
  }
  if (periodic_y()) {
    const std::size_t bytes = (static_cast<std::size_t>(nx_) + 2) * sizeof(T); // ghosts included
    for (int a = 1; a < q; ++a) {
      T* fa = f(a);
      if (ey[a] == 1) std::memcpy(fa + index(-1, -1), fa + index(-1, ny_ - 1), bytes);
      if (ey[a] == -1) std::memcpy(fa + index(-1, ny_), fa + index(-1, 0), bytes);
    }
  }
}

// The sides that are not periodic, in turn: where two write the same corner slot (a diagonal
// leaving a corner node), the later one's value stands.
template <typename T> void Lattice<T>::apply_sides() {
  for (Side side : {Side::Left, Side::Right, Side::Bottom, Side::Top})
    if (sides_[static_cast<int>(side)].kind != BoundaryKind::Periodic) apply_side(side);
}

template <typename T> void Lattice<T>::apply_side(Side side) {
  using namespace d2q9;
  const SideBoundary& b = sides_[static_cast<int>(side)];
  const SideGeometry n = side_normal(side);
  const bool vertical = n.nx != 0;
  const int count = vertical ? ny_ : nx_;
  const double length = count;
  T* fa[q];
  for (int a = 0; a < q; ++a) fa[a] = f(a);
  // A wall or inlet at rest needs no density: its bounce-back has no wall term.
  const bool needs_moments =
      b.kind == BoundaryKind::Pressure || b.velocity[0] != 0.0 || b.velocity[1] != 0.0;
  // Down a vertical side every node's slots lie on lines of their own, rows apart, that the
  // sweep has long left: fetch those of the nodes a few rows on (bench cavity 1024^2, one
  // thread, a profile: the sides' share of the lattice's samples 4.0 to 3.3 % in double and
  // 9.7 to 8.1 % in float).
  constexpr int ahead = 16;
  const int column = n.nx < 0 ? 0 : nx_ - 1;
  for (int s = 0; s < count; ++s) {
    const int i = vertical ? column : s;
    const int j = vertical ? s : (n.ny < 0 ? 0 : ny_ - 1);
    const std::size_t xf = index(i, j);
    if (vertical && s + ahead < count) {
      const std::size_t next = index(column, s + ahead);
      __builtin_prefetch(kind_.data() + next);
      for (int a = 0; a < q; ++a) {
        const bool out = ex[a] * n.nx + ey[a] * n.ny == 1;
        if (needs_moments || out) __builtin_prefetch(fa[a] + next);
        if (out) __builtin_prefetch(fa[opposite[a]] + index(column + ex[a], s + ahead + ey[a]), 1);
      }
    }
    if (kind_[xf] != static_cast<std::uint8_t>(NodeKind::Fluid)) continue;
    double rho = 0.0, ux = 0.0, uy = 0.0;
    if (needs_moments) node_moments(fa, xf, rho, ux, uy);
    double uwx = b.velocity[0], uwy = b.velocity[1];
    if (b.kind == BoundaryKind::Pressure) {
      // Wall velocity extrapolated from the two nodes next to the boundary.
      const std::size_t xff = index(i - n.nx, j - n.ny);
      uwx = ux;
      uwy = uy;
      if (kind_[xff] == static_cast<std::uint8_t>(NodeKind::Fluid)) {
        double rho2, ux2, uy2;
        node_moments(fa, xff, rho2, ux2, uy2);
        uwx = 1.5 * ux - 0.5 * ux2;
        uwy = 1.5 * uy - 0.5 * uy2;
      }
    }
    for (int a = 1; a < q; ++a) {
      if (ex[a] * n.nx + ey[a] * n.ny != 1) continue;
      const std::size_t target = index(i + ex[a], j + ey[a]);
      const T f_in = fa[a][xf];
      T f_out;
      if (b.kind == BoundaryKind::Pressure) {
        // Anti-bounce-back (Ginzburg, Verhaeghe & d'Humieres 2008): the symmetric equilibrium at
        // the prescribed density fixes the pressure.
        const double eu = ex[a] * uwx + ey[a] * uwy;
        const double feq_sym = w[a] * b.rho * (1.0 + 4.5 * eu * eu - 1.5 * (uwx * uwx + uwy * uwy));
        f_out = T(2.0 * feq_sym) - f_in;
      } else {
        double scale = 1.0;
        if (b.kind == BoundaryKind::Velocity && b.profile == Profile::Parabolic) {
          // Parabola through both ends of the side, evaluated where the link cuts the wall.
          const double t = s + 0.5 + 0.5 * (vertical ? ey[a] : ex[a]);
          scale = 4.0 * t * (length - t) / (length * length);
        }
        // Moving halfway bounce-back (Ladd 1994): -6 w_a rho_w (e_a . u_w).
        const double eu = scale * (ex[a] * uwx + ey[a] * uwy);
        f_out = f_in - T(6.0 * w[a] * rho * eu);
      }
      fa[opposite[a]][target] = f_out;
    }
  }
}

template void Lattice<float>::apply_periodic();
template void Lattice<double>::apply_periodic();
template void Lattice<float>::apply_sides();
template void Lattice<double>::apply_sides();
template void Lattice<float>::apply_side(Side);
template void Lattice<double>::apply_side(Side);

} // namespace hf::lbm
