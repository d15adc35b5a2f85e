// A D2Q9 lattice Boltzmann fluid with side boundaries, discs as moving curved walls and injection.
// Everything is in lattice units (dx = dt = 1); see units.hpp for the conversion from model units.
// T is the storage and arithmetic type of the populations (float or double); forces, torques and
// masses are accumulated in double.
#pragma once
#include "hf/lbm/aligned_buffer.hpp"
#include "hf/lbm/d2q9.hpp"
#include "hf/lbm/link_weights.hpp"
#include "hf/lbm/params.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace hf::lbm {

// ClosedPore: fluid left out of every pass until a connection opens (LatticeParams::skip_closed).
enum class NodeKind : std::uint8_t { Fluid = 0, Wall = 1, Particle = 2, ClosedPore = 3 };

// Health figures of the last step; a step that breaks them throws hf::RunError.
struct Health {
  std::int64_t step = 0;
  double max_mach = 0.0; // max |u| / c_s over the fluid nodes
};

// Whether compact steps with this setting gather and scatter, in this build on this machine
// (LatticeParams::indexed_access; compact_steps.cpp).
bool uses_gathers(IndexedAccess access);

template <typename T> class Lattice {
public:
  // Below these sizes a loop runs on one thread: on a shared machine a parallel region costs more
  // than the work it splits.
  static constexpr std::int64_t min_parallel_nodes = 1 << 15;
  static constexpr int min_parallel_discs = 16;
  static constexpr int min_parallel_rows = 64; // rows whose runs are rebuilt
  static constexpr std::size_t min_parallel_links = 1 << 13;

  explicit Lattice(const LatticeParams& params);
  // The bytes a node holds in the arrays every lattice has (pop_, density_, kind_, owner_,
  // pore_of_), a lower bound on what a lattice of nx x ny nodes and its ring of ghosts needs.
  static constexpr double bytes_per_node() {
    return double((d2q9::q + 1) * sizeof(T) + sizeof(std::uint8_t) + 2 * sizeof(std::int32_t));
  }

  // Geometry and boundaries. All sides start periodic; a side set to Periodic pairs its opposite.
  void set_boundary(Side side, const SideBoundary& boundary);
  const SideBoundary& boundary(Side side) const { return sides_[static_cast<int>(side)]; }
  void set_solid(int i, int j, bool solid); // static solid mask (walls, porous matrix)
  int add_disc(const Disc& disc);           // returns the disc's index
  // A new state, e.g. from a coupled DEM at a window start; the nodes it uncovers are refilled
  // (and the overlapped ones re-owned) at the start of the next step.
  void update_disc(int k, const Disc& disc);
  Disc disc(int k) const;
  int disc_count() const { return static_cast<int>(px_.size()); }
  void set_injection(const Injection& injection);

  // Initial state: equilibrium at (rho, ux, uy) on every fluid node.
  void set_equilibrium(double rho, double ux, double uy);
  void set_node_equilibrium(int i, int j, double rho, double ux, double uy);

  // Advance n steps. Throws hf::RunError (what, node, step) if the fluid goes unstable.
  void step(int n = 1);
  std::int64_t time_step() const { return step_; }

  // Hydrodynamic force and torque on disc k, averaged over the steps since reset_forces().
  std::array<double, 2> force(int k) const;
  double torque(int k) const;
  // How disc k's force and torque respond at once to its own velocity and angular velocity
  // through the wall term of the curved boundary: {D_t, D_r} with dF = -D_t du (D_t the largest
  // eigenvalue of the 2x2 response) and dT = -D_r domega, averaged like the force. A coupled DEM
  // integrates that drag implicitly (PROTOCOL.md, drag).
  std::array<double, 2> drag(int k) const;
  // Whether disc k felt the fluid since reset_forces(): it had a boundary link, or covered or
  // released fluid. A disc that did not has zero force, torque and drag.
  bool felt_fluid(int k) const { return pfelt_[k] != 0; }
  void reset_forces();
  std::int64_t force_steps() const { return force_steps_; }

  // Fields at the last step. Non-fluid nodes report rho0 and zero velocity. After compact steps
  // the first reader copies the fluid into the dense array, so these are not for several threads
  // at once.
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  NodeKind kind(int i, int j) const { return static_cast<NodeKind>(kind_[index(i, j)]); }
  double density(int i, int j) const;
  std::array<double, 2> velocity(int i, int j) const;
  // Row-major arrays of nx * ny values, i fastest.
  void density_field(std::vector<double>& rho) const;
  void velocity_field(std::vector<double>& ux, std::vector<double>& uy) const;
  void kind_field(std::vector<std::uint8_t>& kind) const;
  // The fluid's mass: the density summed over the fluid nodes, and the mass of each pore still
  // closed (its nodes' populations wait, stale, for it to wake).
  double total_mass() const;
  std::int64_t fluid_nodes() const;
  std::int64_t closed_pore_nodes() const;
  // Fluid nodes the last step updated, from the runs (cheap, unlike fluid_nodes()); and how many
  // closed-pore nodes have been opened so far.
  std::int64_t active_nodes() const { return active_nodes_; }
  // Whether the last step() went over the fluid nodes alone (LatticeParams::compact_steps).
  bool stepped_compact() const { return stepped_compact_; }
  std::int64_t opened_nodes() const { return opened_nodes_; }

  Health health() const { return health_; }
  double injected_mass() const { return injected_mass_; }
  double region_pressure() const; // mean c_s^2 rho over the injection region's fluid nodes

  const LatticeParams& params() const { return params_; }

private:
  struct Run {
    // Padded node indices [begin, end) in one row: its fluid nodes, widened to whole vectors.
    std::int32_t begin, end;
  };
  // One boundary link of a disc, a flat 40-byte record so the link pass streams through memory:
  // fluid node x_f, solid node x_b, next node x_ff = x_f - e_a (x_f itself where x_ff is not
  // fluid), direction a towards the solid, whether Yu's interpolation applies, x_f - x_c and the
  // wall fraction when the link was built (the link pass derives the wall point and the weights
  // from them, the wall fraction afresh once the disc has moved).
  struct Link {
    std::int32_t node, target, far;
    std::uint8_t dir, interpolated;
    double ox, oy, delta;
  };
  // A closed pore, lumped: fluid at rest at one density, mass over volume, whose volume follows
  // the discs that bound it; a disc's face on it is sum 2 w_a e_a over the links from the pore's
  // nodes into the disc, so the pore pushes it with (rho - rho0) face, the force its links would
  // give at that uniform density, and the disc's motion v changes the volume by v . face / c_s^2.
  struct Pore {
    double volume, mass;
    bool awake = false; // woken: every node of it is fluid again
  };
  struct PoreFace {
    std::int32_t pore;
    double gx, gy;
  };
  struct MaskLinks {
    std::vector<std::int32_t> node, target;
    std::vector<std::uint8_t> dir;
  };

  // Node (i, j) sits at lead_ + i in padded row j + 1; lead_ is one cache line, so every row's
  // first node, and with stride_ a multiple of it every vector of nodes, starts on a line.
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j + 1) * stride_ + static_cast<std::size_t>(lead_ + i);
  }
  int column(std::size_t node) const { return static_cast<int>(node % stride_) - lead_; }
  int row(std::size_t node) const { return static_cast<int>(node / stride_) - 1; }
  // Post-collision populations of direction a, indexed by node, whichever AA phase the array is in,
  // brought up to date from compact steps first. Whoever may write them makes compact steps copy
  // them in again.
  T* f(int a) {
    sync_dense();
    compact_.current = false;
    return pop_.data() + slot_offset(a, swapped_);
  }
  const T* f(int a) const {
    sync_dense();
    return pop_.data() + slot_offset(a, swapped_);
  }
  // AA pattern (Bailey et al. 2009), one array updated in place. After an even step the value for
  // (a, x) sits at the node itself in the opposite direction's slot; after an odd step it has
  // already been streamed to the slot of direction a at x + e_a.
  std::ptrdiff_t slot_offset(int a, bool swapped) const {
    const auto n = static_cast<std::ptrdiff_t>(n_);
    if (swapped) return d2q9::opposite[a] * n;
    return a * n + d2q9::ey[a] * static_cast<std::ptrdiff_t>(stride_) + d2q9::ex[a];
  }
  bool periodic_x() const { return sides_[0].kind == BoundaryKind::Periodic; }
  bool periodic_y() const { return sides_[2].kind == BoundaryKind::Periodic; }
  // Padded index of (i, j) after periodic wrapping; a ghost node where the side is not periodic.
  std::size_t wrapped(int i, int j) const;
  void node_moments(std::size_t node, double& rho, double& ux, double& uy) const;
  // The same from fa[a] = f(a), taken once by a caller that visits many nodes (f() checks the
  // compact array's state on every call).
  void node_moments(const T* const* fa, std::size_t node, double& rho, double& ux,
                    double& uy) const;
  // Equilibrium at (rho, ux, uy) on one node, as set_node_equilibrium without asking for a new
  // search for closed pores.
  void write_equilibrium(std::size_t node, double rho, double ux, double uy);
  int threads() const; // OpenMP threads for the parallel loops
  // Visit the in-domain nodes whose centre lies between radii r_in and r_out of disc k (nearest
  // periodic image), as fn(i, j, node) with i, j unwrapped around the disc centre.
  template <typename Fn> void for_band(int k, double r_in, double r_out, Fn&& fn) const;

  // Step phases, each in its own source file.
  void move_discs();                                                         // geometry.cpp
  void paint_disc(int k, double margin, bool account);                       // geometry.cpp
  void travel(int k, double distance);                                       // geometry.cpp
  void settle_released(bool account);                                        // geometry.cpp
  void reclaim_overlapped();                                                 // geometry.cpp
  void mark_links_near_changes();                                            // geometry.cpp
  void build_bins(double margin);                                            // geometry.cpp
  void refresh_bins();                                                       // geometry.cpp
  const std::vector<int>& bin_of(std::size_t node) const;                    // geometry.cpp
  double surface_distance(int k, std::size_t node) const;                    // geometry.cpp
  bool covers(int k, std::size_t node) const;                                // geometry.cpp
  void build_links(int k);                                                   // geometry.cpp
  void build_mask_links();                                                   // geometry.cpp
  void rebuild_runs(int j);                                                  // geometry.cpp
  void refresh_geometry();                                                   // geometry.cpp
  bool open_side_at(int i, int j) const;                                     // closed_pores.cpp
  bool at_rest(std::size_t node) const;                                      // closed_pores.cpp
  void find_closed_pores();                                                  // closed_pores.cpp
  void add_pore_face(int k, int i, int j, std::size_t node);                 // closed_pores.cpp
  void apply_pore_pressure();                                                // closed_pores.cpp
  void displace_pores(int k, double dx, double dy);                          // closed_pores.cpp
  void wake_pore(std::int32_t pore, const std::vector<std::int32_t>& fresh); // closed_pores.cpp
  void wake_pores_beside(int k);                                             // closed_pores.cpp
  double closed_pore_mass() const;                                           // closed_pores.cpp
  void open_node(std::size_t node, bool refill);                             // closed_pores.cpp
  void join_pores(const std::vector<std::int32_t>& fresh);                   // closed_pores.cpp
  double pore_density(std::int32_t pore) const {
    return pore >= 0 ? pores_[static_cast<std::size_t>(pore)].mass /
                           pores_[static_cast<std::size_t>(pore)].volume
                     : params_.rho0;
  }
  void open_pores(const std::vector<std::int32_t>& fresh); // closed_pores.cpp, fresh sorted
  bool apply_disc_links(bool with_sides);                  // curved_boundary.cpp
  void order_link_parts(int parts, std::int64_t extra);    // curved_boundary.cpp
  void disc_links(int k, int next_disc, T* const (&fa)[d2q9::q]); // curved_boundary.cpp
  void rest_disc_links(int k, T* const (&fa)[d2q9::q]);    // curved_boundary.cpp
  void flush_rest_sums();                                  // curved_boundary.cpp
  void index_rest_sums();                                  // curved_boundary.cpp
  void apply_mask_links();                                 // curved_boundary.cpp
  void apply_periodic();                                   // side_boundaries.cpp
  void apply_sides();                                      // side_boundaries.cpp
  void apply_side(Side side);                              // side_boundaries.cpp
  bool zou_he_node(Side side, int i, int j, double rho_node, double ux_in, double uy_in,
                   T* const* fa);                          // side_boundaries.cpp
  void stream_collide();                                   // stream_collide.cpp
  bool compact_eligible() const;                           // compact_steps.cpp
  void build_compact();                                    // compact_steps.cpp
  void compact_step(int n);                                // compact_steps.cpp
  void copy_compact(bool in) const;                        // compact_steps.cpp
  // The dense array as the compact steps left the fluid. Not for several threads at once (see
  // the fields above).
  void sync_dense() const {
    if (!compact_.ahead) return;
    copy_compact(false);
    compact_.ahead = false;
  }
  double compact_mass() const; // total_mass() from the compact array (compact_steps.cpp)
  void add_link_sums(int k, const LinkSums& s) {
    fx_sum_[k] += s.fx;
    fy_sum_[k] += s.fy;
    t_sum_[k] += s.torque;
    dxx_sum_[k] += s.dxx;
    dxy_sum_[k] += s.dxy;
    dyy_sum_[k] += s.dyy;
    dr_sum_[k] += s.dr;
  }
  void inject();                // injection.cpp
  // The injection region's fluid nodes: their count and total density, each node's summed
  // first in node_moments' order (injection.cpp).
  struct RegionMass {
    double mass = 0.0;
    std::int64_t nodes = 0;
  };
  RegionMass region_mass() const;
  bool last_step_sound() const; // no bad node and no Mach past the limit (health.cpp)
  void check_health();          // health.cpp
  [[noreturn]] void report_instability(const char* what, std::size_t node) const; // health.cpp

  LatticeParams params_;
  int nx_, ny_;
  static constexpr int lead_ = 64 / sizeof(T);
  std::size_t stride_, n_;
  // q * n_ populations, laid out as f() describes; mutable: the readers bring it up to date from
  // the compact steps (sync_dense).
  mutable AlignedBuffer<T> pop_;
  bool swapped_ = false;     // the AA phase: true after an even step
  AlignedBuffer<T> density_; // density of the fluid nodes at the last step, when density_valid_
  bool density_valid_ = false;
  std::vector<std::uint8_t> kind_;
  std::vector<std::int32_t> owner_; // disc owning a Particle node, -1 otherwise
  std::vector<std::vector<Run>> runs_;
  std::vector<std::uint8_t> row_dirty_;
  std::vector<std::int32_t> row_active_;  // fluid nodes in each row's runs
  std::vector<std::uint8_t> row_widened_; // a run of the row covers non-fluid nodes
  std::int64_t active_nodes_ = 0;
  bool pores_dirty_ = true;  // find the closed pores again before the next step
  bool pores_found_ = false; // closed pores are in use: nodes a disc uncovers may join them
  std::int64_t opened_nodes_ = 0;
  std::vector<std::int32_t> pore_of_; // pore of a ClosedPore node, -1 otherwise
  std::vector<Pore> pores_;
  std::vector<std::vector<std::int32_t>> pore_nodes_; // per pore; some may have opened since
  std::vector<std::vector<PoreFace>> pore_faces_;     // per disc
  bool mask_dirty_ = true;
  // The fluid nodes as one list, for scenes whose geometry stays put (compact_steps.cpp): their
  // padded indices, the slots odd steps read (direction by direction), the dense addresses before
  // an even step, and the populations, nine arrays of stride slots (the tables have node.size()
  // entries a direction). The links of discs at rest, as
  // updates: those that run before the sweep first (early of them), then the others in the order of
  // the sweep's blocks of their later node (block_first per block of nodes; parts, how many
  // parts the sweep goes in): the compact slot of f_in, where f_out goes too, the slots of xf's
  // value away from the wall and of x_ff's towards it (which is which flips with the phase), Yu et
  // al.'s weights, f_in + f_out summed over the steps of the call, the link's place in
  // RestSums::pair, and f_in as it was before the link ran for the next step (until that step is
  // taken).
  struct CompactLinks {
    std::vector<std::int32_t> block_first, in, own, far, link;
    std::vector<T> arrived, near;
    std::vector<double> pair;
    std::vector<T> saved;
    std::int32_t early = 0;
    int parts = 1;
  };
  struct Compact {
    std::vector<std::int32_t> node, odd;
    std::vector<std::ptrdiff_t> even;
    AlignedBuffer<T> f;
    std::size_t stride = 0; // slots a direction in f: the fluid nodes rounded up to whole lines
    CompactLinks links;
    bool valid = false;
    // f holds what the dense array does: nothing wrote to it since compact steps copied f out
    // (copying in costs about as much as two compact steps of a packing at f = 0.2, since it
    // touches every line of the dense array with a fluid node on it).
    bool current = false;
    // f is ahead of the dense array: compact steps ran since they last copied f out. Copying out
    // costs about as much as seven compact steps of the porous mask (bench, a profile), so it
    // waits until something reads or writes the dense array, or changes the geometry.
    bool ahead = false;
  };
  mutable Compact compact_; // mutable: see pop_
  bool stepped_compact_ = false;
  static constexpr double max_compact_fraction = 0.5; // fluid nodes over all, for compact steps
  std::array<SideBoundary, 4> sides_;

  // Discs, structure-of-arrays.
  std::vector<double> px_, py_, pvx_, pvy_, pomega_, pr_;
  std::vector<std::uint8_t> pinverse_, pmoving_;
  std::vector<std::uint8_t> pdirty_; // links to rebuild: nodes near the disc changed side
  std::vector<double> bx_, by_;      // centre when the links were built
  std::vector<double> pslack_;       // distance from the surface to the nearest node, last paint
  std::vector<double> ptravel_;      // distance the surface moved since the last paint
  // A repaint looks at the nodes within the distance travelled of the surface, where any that
  // changed side must be, and this much more: the slack it finds is capped there, but the node
  // nearest a surface is almost always nearer (bench moving_discs: the same 319 226 repaints with
  // 0.1 as with 0.5, 2.1 instead of 9.1 million nodes looked at).
  static constexpr double repaint_spare = 0.1;
  std::vector<double> fx_sum_, fy_sum_, t_sum_;
  std::vector<std::uint8_t> pfelt_; // see felt_fluid()
  // Displacement of each disc since the pores were found or it last woke those beside it.
  std::vector<std::array<double, 2>> pore_shift_;
  std::vector<double> dxx_sum_, dxy_sum_, dyy_sum_, dr_sum_; // wall-term response, see drag()
  std::vector<std::vector<Link>> links_;
  // The link pass's parts, one a thread, which one done early may help with (TwoEndedSplit): the
  // discs of part t are link_order_[link_part_[t], link_part_[t + 1]) and lie in one stretch of
  // the lattice (order_link_parts).
  std::vector<std::int32_t> link_order_;
  std::vector<std::int32_t> link_part_;
  int link_parts_age_ = 0;            // passes since the split
  std::int64_t link_parts_extra_ = 0; // the last part's work besides its links
  // A disc at rest where its links were built: its momentum exchange is linear in f_in + f_out of
  // each link, so the link passes add those up over the steps (steps[k] of them) and
  // flush_rest_sums turns them into the force, torque and drag once, at the end of a call or
  // before links change. pair holds every disc's links, disc k's from first[k], in links_[k]'s
  // order. Summed every step instead, a forces pass took a fifth of the compact steps of a packing.
  struct RestSums {
    std::vector<std::int32_t> first, steps;
    std::vector<double> pair;
  };
  RestSums rest_;
  std::vector<std::pair<std::int32_t, std::int32_t>> released_; // (node, former owner)
  std::vector<std::int32_t> changed_; // nodes that changed side in the current geometry update
  static constexpr int bin_size = 16; // coarse grid of disc bounding boxes, for overlaps
  std::vector<std::vector<int>> bins_;
  std::vector<int> inverse_discs_;
  // Each disc's centre and radius when the bins were built, with bin_slack nodes to spare, so
  // that they hold until a disc has moved that far (refresh_bins).
  static constexpr double bin_slack = 2.0;
  std::vector<std::array<double, 3>> bin_at_;
  MaskLinks mask_links_;
  std::int64_t force_steps_ = 0;

  Injection injection_;
  std::vector<std::int32_t> region_;
  double ramp_start_ = 0.0;
  std::int64_t ramp_step0_ = 0;
  double injected_mass_ = 0.0;

  std::int64_t step_ = 0;
  Health health_;
  double max_u2_ = 0.0;
  std::int64_t bad_nodes_ = 0;
};

} // namespace hf::lbm
