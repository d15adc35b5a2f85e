// Lattice construction, configuration, the step sequence and field access.
#include "hf/lbm/lattice.hpp"

#include "hf/errors.hpp"
#include "hf/number_text.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::lbm {

namespace {

const char* side_name(Side s) {
  switch (s) {
  case Side::Left:
    return "left";
  case Side::Right:
    return "right";
  case Side::Bottom:
    return "bottom";
  case Side::Top:
    return "top";
  }
  return "?";
}

Side opposite_side(Side s) {
  switch (s) {
  case Side::Left:
    return Side::Right;
  case Side::Right:
    return Side::Left;
  case Side::Bottom:
    return Side::Top;
  case Side::Top:
    return Side::Bottom;
  }
  return s;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw UsageError("lbm: " + what);
}

void validate(const LatticeParams& p) {
  require(p.nx >= 2 && p.ny >= 2, "nx and ny must be at least 2 (got " + std::to_string(p.nx) +
                                      " x " + std::to_string(p.ny) + ")");
  require(std::isfinite(p.tau) && p.tau > 0.5,
          "tau must be greater than 1/2 (got " + number_text(p.tau) + ")");
  require(p.collision != Collision::Trt || (std::isfinite(p.magic) && p.magic > 0.0),
          "TRT magic parameter must be positive (got " + number_text(p.magic) + ")");
  require(std::isfinite(p.rho0) && p.rho0 > 0.0, "rho0 must be positive");
  require(std::isfinite(p.body_force[0]) && std::isfinite(p.body_force[1]),
          "body_force must be finite");
  require(std::isfinite(p.max_mach) && p.max_mach > 0.0, "max_mach must be positive");
  require(p.threads >= 0, "threads must be 0 (default) or positive");
  require(std::isfinite(p.pore_wake) && p.pore_wake > 0.0 && p.pore_wake <= 0.5,
          "pore_wake must be in (0, 0.5] lattice spacings (got " + number_text(p.pore_wake) + ")");
}

} // namespace

template <typename T>
Lattice<T>::Lattice(const LatticeParams& params) : params_(params), nx_(params.nx), ny_(params.ny) {
  validate(params);
  // A row holds the lead, nx_ nodes and the right ghost, rounded up to whole cache lines.
  stride_ = (static_cast<std::size_t>(lead_ + nx_ + 1) + lead_ - 1) / lead_ * lead_;
  // Each direction's array starts on a cache line, 256 bytes past a 4 KiB page multiple from the
  // previous one: a store to one array and a load from another at the same page offset would look
  // dependent to the CPU (4K aliasing) and stall the in-place update.
  const std::size_t page = 4096 / sizeof(T);
  n_ = (stride_ * static_cast<std::size_t>(ny_ + 2) + page - 1) / page * page + 256 / sizeof(T);
  // Huge pages for the dense arrays: alternating runs, three each, bench moving_discs on one
  // thread 53.6 to 60.9 MLUPS and the cavity at 1024^2 on two 375 to 421 (their references as
  // much faster: both fractions the same), borehole_small's LBM compute 5 % less (three pairs).
  // Not for the compact copy, whose steps they do not speed up (the mask 143 against 138 MLUPS).
  pop_ = AlignedBuffer<T>(d2q9::q * n_, true);
  density_ = AlignedBuffer<T>(n_, true);
  kind_.assign(n_, static_cast<std::uint8_t>(NodeKind::Wall));
  owner_.assign(n_, -1);
  pore_of_.assign(n_, -1);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) kind_[index(i, j)] = static_cast<std::uint8_t>(NodeKind::Fluid);
  runs_.resize(static_cast<std::size_t>(ny_));
  row_active_.assign(static_cast<std::size_t>(ny_), 0);
  row_widened_.assign(static_cast<std::size_t>(ny_), 0);
  row_dirty_.assign(static_cast<std::size_t>(ny_), 1);
  set_equilibrium(params_.rho0, 0.0, 0.0);
}

template <typename T> void Lattice<T>::set_boundary(Side side, const SideBoundary& b) {
  sync_dense(); // the compact steps' nodes and slots are those of the old geometry
  const std::string name = std::string("boundary ") + side_name(side);
  require(std::isfinite(b.velocity[0]) && std::isfinite(b.velocity[1]),
          name + ": velocity must be finite");
  const double speed = std::hypot(b.velocity[0], b.velocity[1]);
  require(d2q9::mach_number(speed) < params_.max_mach, name + ": velocity " + number_text(speed) +
                                                           " exceeds the Mach limit " +
                                                           number_text(params_.max_mach));
  require(b.kind != BoundaryKind::Pressure || (std::isfinite(b.rho) && b.rho > 0.0),
          name + ": pressure density rho must be positive");
  sides_[static_cast<int>(side)] = b;
  pores_dirty_ = true;
  const Side other = opposite_side(side);
  const bool periodic = b.kind == BoundaryKind::Periodic;
  if (periodic != (sides_[static_cast<int>(other)].kind == BoundaryKind::Periodic)) {
    // Keep the pair consistent: periodic both or neither.
    sides_[static_cast<int>(other)] = periodic ? b : SideBoundary{BoundaryKind::Wall};
  }
  mask_dirty_ = true;
  std::fill(pdirty_.begin(), pdirty_.end(), 1);
  bin_at_.clear(); // the bins wrap round periodic sides only
}

template <typename T> void Lattice<T>::set_solid(int i, int j, bool solid) {
  sync_dense(); // the compact steps' nodes and slots are those of the old geometry
  require(i >= 0 && i < nx_ && j >= 0 && j < ny_,
          "solid node (" + std::to_string(i) + ", " + std::to_string(j) + ") outside the lattice");
  const std::size_t node = index(i, j);
  if (owner_[node] >= 0) return; // a disc covers it; the disc's shape wins
  kind_[node] = static_cast<std::uint8_t>(solid ? NodeKind::Wall : NodeKind::Fluid);
  pores_dirty_ = true;
  if (!solid) set_node_equilibrium(i, j, params_.rho0, 0.0, 0.0);
  row_dirty_[static_cast<std::size_t>(j)] = 1;
  mask_dirty_ = true;
  std::fill(pdirty_.begin(), pdirty_.end(), 1);
}

template <typename T> int Lattice<T>::add_disc(const Disc& d) {
  sync_dense(); // the compact steps' nodes and slots are those of the old geometry
  const int k = disc_count();
  const std::string name = "disc " + std::to_string(k);
  require(std::isfinite(d.radius) && d.radius > 0.0, name + ": radius must be positive");
  require(std::isfinite(d.x) && std::isfinite(d.y) && d.x >= 0.0 && d.x <= nx_ && d.y >= 0.0 &&
              d.y <= ny_,
          name + ": centre (" + number_text(d.x) + ", " + number_text(d.y) +
              ") outside the domain [0, " + std::to_string(nx_) + "] x [0, " + std::to_string(ny_) +
              "]");
  require(std::isfinite(d.vx) && std::isfinite(d.vy) && std::isfinite(d.omega),
          name + ": velocity and angular velocity must be finite");
  px_.push_back(d.x);
  py_.push_back(d.y);
  pvx_.push_back(d.vx);
  pvy_.push_back(d.vy);
  pomega_.push_back(d.omega);
  pr_.push_back(d.radius);
  pinverse_.push_back(d.inverse ? 1 : 0);
  pmoving_.push_back(d.motion == Motion::Moving ? 1 : 0);
  pdirty_.push_back(1);
  pslack_.push_back(0.0);
  ptravel_.push_back(0.0);
  bx_.push_back(d.x);
  by_.push_back(d.y);
  fx_sum_.push_back(0.0);
  fy_sum_.push_back(0.0);
  t_sum_.push_back(0.0);
  pfelt_.push_back(0);
  pore_shift_.push_back({0.0, 0.0});
  dxx_sum_.push_back(0.0);
  dxy_sum_.push_back(0.0);
  dyy_sum_.push_back(0.0);
  dr_sum_.push_back(0.0);
  links_.emplace_back();
  pore_faces_.emplace_back();
  pores_dirty_ = true;
  // A new disc paints its whole interior, an inverse disc the whole lattice outside its circle;
  // later moves touch only a band around the surface.
  const double margin = d.inverse ? double(nx_ + ny_) : d.radius + 2.0;
  paint_disc(k, margin, false);
  changed_.clear(); // a new disc only covers nodes; every disc's links are rebuilt anyway
  std::fill(pdirty_.begin(), pdirty_.end(), 1);
  return k;
}

template <typename T> void Lattice<T>::update_disc(int k, const Disc& d) {
  sync_dense(); // the compact steps' nodes and slots are those of the old geometry
  // Called for every particle every window: a message is built only when a check fails (built
  // every time, it and the string and heap calls under it took 6.6 % of all samples of a
  // borehole_small run, 1.2 % after).
  if (k < 0 || k >= disc_count()) require(false, "update_disc: no disc " + std::to_string(k));
  const char* fault = nullptr;
  if (!(std::isfinite(d.radius) && d.radius > 0.0))
    fault = "radius must be positive";
  else if (!(std::isfinite(d.x) && std::isfinite(d.y) && d.x >= 0.0 && d.x <= nx_ && d.y >= 0.0 &&
             d.y <= ny_))
    fault = "centre outside the domain";
  else if (bool(pinverse_[k]) != d.inverse)
    fault = "cannot change between disc and inverse disc";
  if (fault != nullptr) require(false, "disc " + std::to_string(k) + ": " + fault);
  // Called for every particle every window: sqrt, not hypot (no overflow to guard against here,
  // the centre was checked above).
  const double jx = d.x - px_[k], jy = d.y - py_[k];
  const double jump = std::sqrt(jx * jx + jy * jy) + std::abs(d.radius - pr_[k]);
  pvx_[k] = d.vx;
  pvy_[k] = d.vy;
  pomega_[k] = d.omega;
  pmoving_[k] = d.motion == Motion::Moving ? 1 : 0;
  if (jump > 0.0) {
    // The links follow a moved centre by themselves (link_disc); a new radius needs new ones,
    // and the lumped volume of a pore follows a moved surface only: a new radius wakes them.
    if (d.radius != pr_[k]) {
      pdirty_[k] = 1;
      wake_pores_beside(k);
    } else {
      displace_pores(k, jx, jy);
    }
    px_[k] = d.x;
    py_[k] = d.y;
    pr_[k] = d.radius;
    // Released nodes settle at the next step, all at once.
    travel(k, jump);
  }
}

template <typename T> Disc Lattice<T>::disc(int k) const {
  return Disc{px_[k],
              py_[k],
              pvx_[k],
              pvy_[k],
              pomega_[k],
              pr_[k],
              bool(pinverse_[k]),
              pmoving_[k] ? Motion::Moving : Motion::Fixed};
}

template <typename T> void Lattice<T>::set_equilibrium(double rho, double ux, double uy) {
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) set_node_equilibrium(i, j, rho, ux, uy);
}

template <typename T>
void Lattice<T>::set_node_equilibrium(int i, int j, double rho, double ux, double uy) {
  pores_dirty_ = true; // the node may no longer be at rest
  write_equilibrium(index(i, j), rho, ux, uy);
}

template <typename T>
void Lattice<T>::write_equilibrium(std::size_t node, double rho, double ux, double uy) {
  for (int a = 0; a < d2q9::q; ++a) f(a)[node] = d2q9::equilibrium<T>(a, T(rho), T(ux), T(uy));
  density_[node] = T(rho);
}

template <typename T> void Lattice<T>::step(int n) {
  // The array holds post-collision populations (as f() presents them). Boundaries first write the
  // slots that fluid nodes will pull from solid and ghost nodes (curved links, mask links,
  // periodic copies, sides); then one fused stream-collide pass over the fluid runs, in place
  // (AA pattern, which flips the layout f() presents); then the source term. A scene whose
  // geometry cannot move goes over its fluid nodes alone instead (compact_steps.cpp).
  if (pores_dirty_) find_closed_pores();
  refresh_geometry();
  stepped_compact_ = compact_eligible();
  if (stepped_compact_) {
    compact_step(n);
    return;
  }
  try {
    for (int s = 0; s < n; ++s) {
      if (pores_dirty_) find_closed_pores();
      move_discs();
      refresh_geometry();
      // Without periodic sides the link pass may apply the sides on one of its threads.
      const bool sides_done = apply_disc_links(!periodic_x() && !periodic_y());
      apply_pore_pressure();
      apply_mask_links();
      apply_periodic();
      if (!sides_done) apply_sides();
      stream_collide();
      swapped_ = !swapped_;
      inject();
      ++step_;
      ++force_steps_;
      check_health();
    }
  } catch (...) {
    flush_rest_sums(); // the forces stay those of the steps counted
    throw;
  }
  flush_rest_sums();
}

template <typename T> std::array<double, 2> Lattice<T>::force(int k) const {
  const double steps = force_steps_ > 0 ? double(force_steps_) : 1.0;
  return {fx_sum_[k] / steps, fy_sum_[k] / steps};
}

template <typename T> double Lattice<T>::torque(int k) const {
  return t_sum_[k] / (force_steps_ > 0 ? double(force_steps_) : 1.0);
}

template <typename T> std::array<double, 2> Lattice<T>::drag(int k) const {
  const double steps = force_steps_ > 0 ? double(force_steps_) : 1.0;
  const double a = dxx_sum_[k] / steps, b = dxy_sum_[k] / steps, d = dyy_sum_[k] / steps;
  const double largest = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  return {largest, dr_sum_[k] / steps};
}

template <typename T> void Lattice<T>::reset_forces() {
  std::fill(fx_sum_.begin(), fx_sum_.end(), 0.0);
  std::fill(fy_sum_.begin(), fy_sum_.end(), 0.0);
  std::fill(t_sum_.begin(), t_sum_.end(), 0.0);
  std::fill(pfelt_.begin(), pfelt_.end(), 0);
  std::fill(dxx_sum_.begin(), dxx_sum_.end(), 0.0);
  std::fill(dxy_sum_.begin(), dxy_sum_.end(), 0.0);
  std::fill(dyy_sum_.begin(), dyy_sum_.end(), 0.0);
  std::fill(dr_sum_.begin(), dr_sum_.end(), 0.0);
  force_steps_ = 0;
}

template <typename T>
void Lattice<T>::node_moments(std::size_t node, double& rho, double& ux, double& uy) const {
  const T* fa[d2q9::q];
  for (int a = 0; a < d2q9::q; ++a) fa[a] = f(a);
  node_moments(fa, node, rho, ux, uy);
}

template <typename T>
void Lattice<T>::node_moments(const T* const* fa, std::size_t node, double& rho, double& ux,
                              double& uy) const {
  using namespace d2q9;
  double r = 0.0, jx = 0.0, jy = 0.0;
  for (int a = 0; a < q; ++a) {
    const double value = fa[a][node];
    r += value;
    jx += ex[a] * value;
    jy += ey[a] * value;
  }
  // Post-collision momentum carries the whole force; the fluid velocity carries half of it.
  rho = r;
  ux = (jx - 0.5 * params_.body_force[0]) / r;
  uy = (jy - 0.5 * params_.body_force[1]) / r;
}

template <typename T> double Lattice<T>::density(int i, int j) const {
  const std::size_t node = index(i, j);
  if (kind_[node] == static_cast<std::uint8_t>(NodeKind::ClosedPore))
    return pore_density(pore_of_[node]);
  if (kind_[node] != static_cast<std::uint8_t>(NodeKind::Fluid)) return params_.rho0;
  double rho, ux, uy;
  node_moments(node, rho, ux, uy);
  return rho;
}

template <typename T> std::array<double, 2> Lattice<T>::velocity(int i, int j) const {
  const std::size_t node = index(i, j);
  if (kind_[node] != static_cast<std::uint8_t>(NodeKind::Fluid)) return {0.0, 0.0};
  double rho, ux, uy;
  node_moments(node, rho, ux, uy);
  return {ux, uy};
}

template <typename T> void Lattice<T>::density_field(std::vector<double>& rho) const {
  rho.resize(static_cast<std::size_t>(nx_) * ny_);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) rho[static_cast<std::size_t>(j) * nx_ + i] = density(i, j);
}

template <typename T>
void Lattice<T>::velocity_field(std::vector<double>& ux, std::vector<double>& uy) const {
  ux.resize(static_cast<std::size_t>(nx_) * ny_);
  uy.resize(ux.size());
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const auto u = velocity(i, j);
      ux[static_cast<std::size_t>(j) * nx_ + i] = u[0];
      uy[static_cast<std::size_t>(j) * nx_ + i] = u[1];
    }
}

template <typename T> void Lattice<T>::kind_field(std::vector<std::uint8_t>& kind) const {
  kind.resize(static_cast<std::size_t>(nx_) * ny_);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) kind[static_cast<std::size_t>(j) * nx_ + i] = kind_[index(i, j)];
}

template <typename T> double Lattice<T>::total_mass() const {
  if (compact_.ahead) return compact_mass() + closed_pore_mass(); // no copy out needed for this
  double mass = 0.0;
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      if (kind_[index(i, j)] == static_cast<std::uint8_t>(NodeKind::Fluid)) mass += density(i, j);
  return mass + closed_pore_mass();
}

template <typename T> std::int64_t Lattice<T>::fluid_nodes() const {
  std::int64_t count = 0;
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      count += kind_[index(i, j)] == static_cast<std::uint8_t>(NodeKind::Fluid);
  return count;
}

template <typename T> std::size_t Lattice<T>::wrapped(int i, int j) const {
  if (periodic_x()) i = (i % nx_ + nx_) % nx_;
  if (periodic_y()) j = (j % ny_ + ny_) % ny_;
  i = std::min(std::max(i, -1), nx_);
  j = std::min(std::max(j, -1), ny_);
  return index(i, j);
}

template <typename T> int Lattice<T>::threads() const {
  return params_.threads > 0 ? params_.threads : omp_get_max_threads();
}

template class Lattice<float>;
template class Lattice<double>;

} // namespace hf::lbm
