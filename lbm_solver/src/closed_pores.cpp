// Closed pores: fluid at rest that no source, open side or moving wall can reach (the pores of an
// intact rock) is left out of every pass until a connection opens. Such fluid stays exactly at
// rest at the reference density if it were updated, so skipping it changes nothing; the grains'
// own motion does not pump a closed pore (the one approximation, see LatticeParams::skip_closed).
#include "hf/lbm/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::lbm {

namespace {
constexpr auto fluid = static_cast<std::uint8_t>(NodeKind::Fluid);
constexpr auto closed = static_cast<std::uint8_t>(NodeKind::ClosedPore);
} // namespace

template <typename T> bool Lattice<T>::open_side_at(int i, int j) const {
  auto open = [this](Side s) {
    const SideBoundary& b = sides_[static_cast<int>(s)];
    return b.kind == BoundaryKind::Velocity || b.kind == BoundaryKind::Pressure ||
           (b.kind == BoundaryKind::Wall && (b.velocity[0] != 0.0 || b.velocity[1] != 0.0));
  };
  return (i == 0 && open(Side::Left)) || (i == nx_ - 1 && open(Side::Right)) ||
         (j == 0 && open(Side::Bottom)) || (j == ny_ - 1 && open(Side::Top));
}

template <typename T> bool Lattice<T>::at_rest(std::size_t node) const {
  // Equilibrium at rest written in T and summed back carries a few units of round-off.
  const double tol = 100.0 * std::numeric_limits<T>::epsilon();
  double rho, ux, uy;
  node_moments(node, rho, ux, uy);
  return std::abs(rho - params_.rho0) <= tol * params_.rho0 && std::abs(ux) <= tol &&
         std::abs(uy) <= tol;
}

template <typename T> void Lattice<T>::find_closed_pores() {
  using namespace d2q9;
  // Under a body force no fluid is at rest at uniform density.
  const bool allowed =
      params_.skip_closed && params_.body_force[0] == 0.0 && params_.body_force[1] == 0.0;
  std::vector<std::uint8_t> source(n_, 0);
  if (injection_.mode != InjectionMode::None)
    for (const std::int32_t node : region_) source[static_cast<std::size_t>(node)] = 1;
  std::vector<std::uint8_t> seen(n_, 0);
  std::vector<std::size_t> component, stack;
  for (int j0 = 0; j0 < ny_; ++j0)
    for (int i0 = 0; i0 < nx_; ++i0) {
      const std::size_t start = index(i0, j0);
      if (seen[start] || (kind_[start] != fluid && kind_[start] != closed)) continue;
      // Flood the connected fluid (the nine velocities link a node to its eight neighbours).
      component.clear();
      stack.assign(1, start);
      seen[start] = 1;
      bool open = !allowed;
      while (!stack.empty()) {
        const std::size_t node = stack.back();
        stack.pop_back();
        component.push_back(node);
        const int i = column(node), j = row(node);
        open = open || source[node] || open_side_at(i, j) || !at_rest(node);
        for (int a = 1; a < q; ++a) {
          const std::size_t nb = wrapped(i + ex[a], j + ey[a]);
          const auto k = kind_[nb];
          if (k == static_cast<std::uint8_t>(NodeKind::Particle)) {
            const int m = owner_[nb];
            open = open || pvx_[m] != 0.0 || pvy_[m] != 0.0 || pomega_[m] != 0.0;
          }
          if (seen[nb] || (k != fluid && k != closed)) continue;
          seen[nb] = 1;
          stack.push_back(nb);
        }
      }
      for (const std::size_t node : component) {
        const std::uint8_t k = open ? fluid : closed;
        if (kind_[node] == k) continue;
        if (k == fluid) set_node_equilibrium(column(node), row(node), params_.rho0, 0.0, 0.0);
        kind_[node] = k;
        row_dirty_[static_cast<std::size_t>(row(node))] = 1;
      }
    }
  std::fill(pdirty_.begin(), pdirty_.end(), 1);
  pores_found_ = allowed;
  pores_dirty_ = false; // last: the equilibria written above do not ask for another search
}

template <typename T> void Lattice<T>::open_pores(const std::vector<std::int32_t>& fresh) {
  using namespace d2q9;
  // Fresh nodes came in closed; each one beside moving fluid opens everything closed it reaches.
  std::vector<std::size_t> stack;
  for (const std::int32_t start : fresh) {
    const auto s = static_cast<std::size_t>(start);
    if (kind_[s] != closed) continue;
    bool beside_fluid = false;
    for (int a = 1; a < q && !beside_fluid; ++a)
      beside_fluid = kind_[wrapped(column(s) + ex[a], row(s) + ey[a])] == fluid;
    if (!beside_fluid) continue;
    stack.assign(1, s);
    kind_[s] = fluid;
    while (!stack.empty()) {
      const std::size_t node = stack.back();
      stack.pop_back();
      const int i = column(node), j = row(node);
      // A closed pore held fluid at rest at the reference density; a fresh node keeps its refill.
      if (!std::binary_search(fresh.begin(), fresh.end(), static_cast<std::int32_t>(node)))
        set_node_equilibrium(i, j, params_.rho0, 0.0, 0.0);
      row_dirty_[static_cast<std::size_t>(j)] = 1;
      changed_.push_back(static_cast<std::int32_t>(node));
      ++opened_nodes_;
      for (int a = 1; a < q; ++a) {
        const std::size_t nb = wrapped(i + ex[a], j + ey[a]);
        if (kind_[nb] != closed) continue;
        kind_[nb] = fluid;
        stack.push_back(nb);
      }
    }
  }
}

template <typename T> std::int64_t Lattice<T>::closed_pore_nodes() const {
  std::int64_t count = 0;
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) count += kind_[index(i, j)] == closed;
  return count;
}

template bool Lattice<float>::open_side_at(int, int) const;
template bool Lattice<double>::open_side_at(int, int) const;
template bool Lattice<float>::at_rest(std::size_t) const;
template bool Lattice<double>::at_rest(std::size_t) const;
template void Lattice<float>::find_closed_pores();
template void Lattice<double>::find_closed_pores();
template void Lattice<float>::open_pores(const std::vector<std::int32_t>&);
template void Lattice<double>::open_pores(const std::vector<std::int32_t>&);
template std::int64_t Lattice<float>::closed_pore_nodes() const;
template std::int64_t Lattice<double>::closed_pore_nodes() const;

} // namespace hf::lbm
