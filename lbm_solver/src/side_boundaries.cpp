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

// The sides that are not periodic, in turn: pressure sides last, since their nodes read what the
// others wrote into their ghosts (and where two write the same corner slot, a diagonal leaving a
// corner node, the later one's value stands).
template <typename T> void Lattice<T>::apply_sides() {
  for (const bool pressure : {false, true})
    for (Side side : {Side::Left, Side::Right, Side::Bottom, Side::Top}) {
      const BoundaryKind kind = sides_[static_cast<int>(side)].kind;
      if (kind != BoundaryKind::Periodic && (kind == BoundaryKind::Pressure) == pressure)
        apply_side(side);
    }
}

// A pressure side's node by Zou & He (1997). The populations that will arrive at x_f from the
// ghost next step are set from those that will arrive from the fluid, f_a(x_f, t+1) =
// f*_a(x_f - e_a, t), so that the node has the density rho_node and the velocity along the side
// (ux_in, uy_in) of the next node in; each unknown's non-equilibrium is its opposite's, and the
// tangential momentum is corrected.
// - Unlike anti-bounce-back it keeps the viscous stress of a flow sheared along the side: plane
//   Couette between two pressure sides had a cross-flow of 13-15 % of the wall speed at every
//   resolution, and a pressure-driven channel's profile was 5.4 % off at every one.
// - The velocity along the side: zero, as Zou & He's channel inlet has it, put a uniform oblique
//   outflow 97 % off at the sides (anti-bounce-back had it to round-off); the side's extrapolated
//   value went unstable.
// Returns false, writing nothing, where a population it needs is not there: a neighbour that is
// not fluid (a disc's links may be writing its slots now), or a corner shared with another
// pressure side, whose ghost is not written before this one.
template <typename T>
bool Lattice<T>::zou_he_node(Side side, int i, int j, double rho_node, double ux_in, double uy_in,
                             T* const* fa) {
  using namespace d2q9;
  const SideGeometry n = side_normal(side);
  const int tx = -n.ny, ty = n.nx;     // a tangent
  auto side_of = [&](int si, int sj) { // the side whose ghost (si, sj) is
    return sj < 0 ? Side::Bottom : sj >= ny_ ? Side::Top : si < 0 ? Side::Left : Side::Right;
  };
  double arriving[q];
  for (int a = 0; a < q; ++a) {
    if (ex[a] * n.nx + ey[a] * n.ny < 0) continue; // from the ghost: unknown
    const int si = i - ex[a], sj = j - ey[a];
    const bool inside = si >= 0 && si < nx_ && sj >= 0 && sj < ny_;
    if (inside ? kind_[index(si, sj)] != static_cast<std::uint8_t>(NodeKind::Fluid)
               : sides_[static_cast<int>(side_of(si, sj))].kind == BoundaryKind::Pressure)
      return false;
    arriving[a] = fa[a][index(si, sj)];
  }
  // Mass and normal momentum of the arrivals: rho u.n = sum_0 + 2 sum_out - rho.
  double along = 0.0, out = 0.0, f_t = 0.0;
  for (int a = 0; a < q; ++a) {
    const int en = ex[a] * n.nx + ey[a] * n.ny;
    if (en == 0) {
      along += arriving[a];
      f_t += 0.5 * (ex[a] * tx + ey[a] * ty) * arriving[a];
    } else if (en > 0) {
      out += arriving[a];
    }
  }
  const double un = (along + 2.0 * out) / rho_node - 1.0; // along the outward normal
  const double ut = ux_in * tx + uy_in * ty;
  for (int b = 1; b < q; ++b) {
    if (ex[b] * n.nx + ey[b] * n.ny != -1) continue;
    const int o = opposite[b];
    const double eun = (ex[b] * n.nx + ey[b] * n.ny) * un; // the normal part of e_b . u
    const double et = ex[b] * tx + ey[b] * ty;
    // 6 w_b rho (e_b . u) for the diagonals' tangential part is rho u_t / 6; with the correction
    // of the tangential momentum, -(e_b . t) (f_t - rho u_t / 3), it makes rho u_t / 2.
    const double value =
        arriving[o] + 6.0 * w[b] * rho_node * eun - et * f_t + 0.5 * et * rho_node * ut;
    fa[b][index(i - ex[b], j - ey[b])] = T(value);
  }
  return true;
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
      // Wall velocity extrapolated from the two nodes next to the boundary (for the fallback).
      const std::size_t xff = index(i - n.nx, j - n.ny);
      uwx = ux;
      uwy = uy;
      // zou_he_node sets the density on the node, half a node in from the side: it is given the
      // side's carried in along the gradient of the second and third nodes. Carried along that
      // of the first and second, the node fed back on itself and a pressure-driven channel
      // oscillated (at 0.4 of the half node it was steady); with no shift the pressure sat on the
      // node (the channel's gradient L / (L - dx) of the nominal).
      double rho_node = b.rho, ux2 = 0.0, uy2 = 0.0;
      if (kind_[xff] == static_cast<std::uint8_t>(NodeKind::Fluid)) {
        double rho2;
        node_moments(fa, xff, rho2, ux2, uy2);
        uwx = 1.5 * ux - 0.5 * ux2;
        uwy = 1.5 * uy - 0.5 * uy2;
        const int i3 = i - 2 * n.nx, j3 = j - 2 * n.ny;
        if (i3 >= 0 && i3 < nx_ && j3 >= 0 && j3 < ny_ &&
            kind_[index(i3, j3)] == static_cast<std::uint8_t>(NodeKind::Fluid)) {
          double rho3, ux3, uy3;
          node_moments(fa, index(i3, j3), rho3, ux3, uy3);
          rho_node = b.rho - 0.5 * (rho2 - rho3);
        }
      }
      // (zou_he_node needs x_ff: where it is not fluid it writes nothing.)
      if (zou_he_node(side, i, j, rho_node, ux2, uy2, fa)) continue;
    }
    for (int a = 1; a < q; ++a) {
      if (ex[a] * n.nx + ey[a] * n.ny != 1) continue;
      const std::size_t target = index(i + ex[a], j + ey[a]);
      const T f_in = fa[a][xf];
      T f_out;
      if (b.kind == BoundaryKind::Pressure) {
        // Where zou_he_node cannot: anti-bounce-back (Ginzburg, Verhaeghe & d'Humieres 2008),
        // the symmetric equilibrium at the prescribed density fixing the pressure.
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
