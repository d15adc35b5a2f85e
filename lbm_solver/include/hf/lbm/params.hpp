// Parameters of a lattice, its side boundaries, its discs and its injection, all in lattice units
// (dx = dt = 1, reference density rho0). Node (i, j) sits at (i + 1/2, j + 1/2), so the domain is
// [0, nx] x [0, ny] and a halfway wall on a side lies exactly on the domain edge.
#pragma once
#include <array>
#include <cstdint>

namespace hf::lbm {

// The closed set of collision operators.
enum class Collision : std::uint8_t { Bgk, Trt };

// How compact steps (only they) reach the slots of other nodes (the odd steps' table, the disc
// links) in an AVX-512 build: by gathers and scatters, or by scalar loads and stores (the odd
// steps put their vectors together from them in registers). The values are the same bit for bit.
// Auto takes gathers on Intel, scalar access elsewhere: each was the faster on the one machine of
// its kind measured, an Intel Xeon and an AMD EPYC (Zen 5) (compact_steps.cpp). It goes by the
// vendor alone: an Intel CPU whose microcode slows its gathers (the mitigation of Gather Data
// Sampling) may do better with Scalar, which lbm_bench --access tells. No case key sets it: the
// results do not depend on it.
enum class IndexedAccess : std::uint8_t { Auto, Gathers, Scalar };

struct LatticeParams {
  int nx = 0;
  int ny = 0;
  Collision collision = Collision::Bgk;
  double tau = 0.8;          // relaxation time of the symmetric (viscous) moments, > 1/2
  double magic = 3.0 / 16.0; // TRT magic parameter Lambda = (tau+ - 1/2)(tau- - 1/2)
  double rho0 = 1.0;         // initial and reference density
  std::array<double, 2> body_force{0.0, 0.0}; // force per unit volume, applied by Guo forcing
  double max_mach = 0.3;                      // a node faster than this (|u| / c_s) stops the run
  bool interpolated_walls = true;             // false: plain (staircase) bounce-back on disc links
  int threads = 0;                            // OpenMP threads, 0 = OpenMP's default
  // Leave out fluid at rest that no source, open side or moving wall reaches (closed pores) until
  // a connection opens or a disc beside it has moved pore_wake nodes (net, counted per disc since
  // the pores were found or it last woke pores) or changed its radius; meanwhile each pore is
  // lumped into one volume at rest whose pressure follows the discs that squeeze it
  // (closed_pores.cpp). pore_wake is in (0, 1/2]: the lumped volume follows small motions only.
  bool skip_closed = false;
  // Step the fluid nodes alone, in one list, where the geometry cannot move and at most half of
  // the lattice is fluid (compact_steps.cpp); the same populations bit for bit, faster in porous
  // scenes. False keeps the dense rows.
  bool compact_steps = true;
  IndexedAccess indexed_access = IndexedAccess::Auto;
  double pore_wake = 0.01;
};

enum class Side : std::uint8_t { Left, Right, Bottom, Top };

enum class BoundaryKind : std::uint8_t {
  Periodic, // paired: left with right, bottom with top
  Wall,     // halfway bounce-back, moving with `velocity` (its tangential part drives the fluid)
  Velocity, // velocity inlet by bounce-back with the inlet velocity (Ladd's moving-wall term)
  Pressure  // constant pressure (density `rho`) on the side, by Zou & He's node
            // (side_boundaries.cpp)
};

enum class Profile : std::uint8_t { Uniform, Parabolic };

struct SideBoundary {
  BoundaryKind kind = BoundaryKind::Periodic;
  std::array<double, 2> velocity{0.0, 0.0}; // wall or inlet velocity (peak value if Parabolic)
  Profile profile = Profile::Uniform;       // parabolic: zero at both ends of the side
  double rho = 1.0;                         // density of a Pressure side, p = c_s^2 rho
};

// How a disc's boundary evolves: Fixed stays where it is (its velocity and angular velocity are
// still the wall velocity, e.g. a spinning cylinder); Moving advances by its velocity every step.
enum class Motion : std::uint8_t { Fixed, Moving };

struct Disc {
  double x = 0.0;
  double y = 0.0;
  double vx = 0.0;
  double vy = 0.0;
  double omega = 0.0; // angular velocity, counter-clockwise positive
  double radius = 0.0;
  bool inverse = false; // true: the fluid is inside the circle and the solid outside
  Motion motion = Motion::Fixed;
};

enum class InjectionMode : std::uint8_t { None, PressureRamp, MassRate };

// Source of the seed's Eq. 7 on the nodes within `radius` of (x, y). PressureRamp raises the mean
// region pressure by `rate` per step from its value when set, up to `ceiling`; MassRate adds `rate`
// mass per step. Pressure is c_s^2 rho, mass a density summed over nodes.
struct Injection {
  InjectionMode mode = InjectionMode::None;
  double x = 0.0;
  double y = 0.0;
  double radius = 0.0;
  double rate = 0.0;
  double ceiling = 0.0;
};

} // namespace hf::lbm
