// Discs of a 2-D discrete element model, per unit thickness, as structure-of-arrays.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hf::dem {

// Bits of Particles::fixed: a fixed degree of freedom keeps the velocity it has (prescribed
// motion).
enum FixedDof : std::uint8_t { kFixX = 1, kFixY = 2, kFixRotation = 4, kFixAll = 7 };

// Units are the case's model units: length, mass per unit thickness, force per unit thickness.
// The solid-interaction force (contacts, bonds, walls) is kept apart from the fluid force, which
// the caller sets and which is held constant over System::step.
struct Particles {
  std::vector<std::int64_t> id;
  std::vector<double> x, y;       // centre
  std::vector<double> vx, vy;     // velocity
  std::vector<double> omega;      // angular velocity, counter-clockwise positive
  std::vector<double> theta;      // rotation since start
  std::vector<double> r;          // radius
  std::vector<double> m;          // mass rho pi r^2
  std::vector<double> inertia;    // m r^2 / 2
  std::vector<double> fx, fy, tq; // contact + bond + wall force and torque of the last step
  std::vector<double> fx_fluid, fy_fluid, tq_fluid; // external (fluid) force and torque
  // Instantaneous fluid drag: the external force acting is fx_fluid - drag vx (likewise y) and the
  // torque tq_fluid - drag_rotation omega, integrated implicitly. A coupled LBM reports these
  // coefficients; treated explicitly, a stiff fluid response on a light disc would oscillate with
  // growing amplitude (drag dt / m > 2). Zero unless the caller sets them.
  std::vector<double> drag, drag_rotation;
  std::vector<double> x0, y0;      // position at start, for the displacement
  std::vector<std::uint8_t> fixed; // FixedDof bits

  std::size_t size() const { return x.size(); }

  // Appends a disc of density rho (mass per unit area) at rest.
  void add(double px, double py, double radius, double rho);

  // Discs from arrays of centres and radii, ids 0..n-1.
  static Particles from_discs(const std::vector<double>& px, const std::vector<double>& py,
                              const std::vector<double>& radius, double rho);

  double displacement_x(std::size_t i) const { return x[i] - x0[i]; }
  double displacement_y(std::size_t i) const { return y[i] - y0[i]; }
  double min_radius() const;
  double max_radius() const;
};

} // namespace hf::dem
