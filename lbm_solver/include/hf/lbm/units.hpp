// Conversion between the case's model units and the lattice units the solver works in, and the
// derived quantities (tau, lattice viscosity, Mach, Reynolds) a user checks before a run.
// 2-D, per unit thickness: density is a mass per area, force a force per unit thickness.
#pragma once
#include <string>

namespace hf::lbm {

struct ModelUnits {
  double dx = 0.0;       // lattice spacing
  double dt = 0.0;       // time step; 0 derives it from tau
  double tau = 0.0;      // relaxation time; 0 derives it from dt (give exactly one of dt, tau)
  double nu = 0.0;       // kinematic viscosity
  double rho = 1.0;      // fluid density (mass per area)
  double velocity = 0.0; // characteristic velocity, for Mach and Reynolds
  double length = 0.0;   // characteristic length, for Reynolds
  double tau_min = 0.51; // refuse tau below this (BGK becomes fragile near 1/2)
  double mach_max = 0.1; // refuse a characteristic lattice Mach number above this
};

class UnitConverter {
public:
  // Derives dt or tau; throws hf::UsageError naming the quantity when the case is not sane.
  explicit UnitConverter(const ModelUnits& units);

  double dx() const { return dx_; }
  double dt() const { return dt_; }
  double tau() const { return tau_; }
  double nu_lattice() const { return (tau_ - 0.5) / 3.0; }
  double velocity_lattice() const { return u_.velocity * dt_ / dx_; }
  double mach() const; // characteristic |u| / c_s in lattice units
  double reynolds() const { return u_.velocity * u_.length / u_.nu; }

  double length_to_lattice(double x) const { return x / dx_; }
  double time_to_steps(double t) const { return t / dt_; }
  double velocity_to_lattice(double u) const { return u * dt_ / dx_; }
  double velocity_to_model(double u) const { return u * dx_ / dt_; }
  double acceleration_to_lattice(double g) const { return g * dt_ * dt_ / dx_; }
  double force_to_model(double f) const { return f * u_.rho * dx_ * dx_ * dx_ / (dt_ * dt_); }
  double torque_to_model(double t) const { return force_to_model(t) * dx_; }
  double force_to_lattice(double f) const { return f / force_to_model(1.0); }
  // Lattice pressure to model pressure, and back; pass c_s^2 (rho - rho0) for a gauge pressure.
  double pressure_to_model(double p) const { return p * u_.rho * dx_ * dx_ / (dt_ * dt_); }
  double pressure_to_lattice(double p) const { return p / pressure_to_model(1.0); }
  double mass_to_model(double m) const { return m * u_.rho * dx_ * dx_; }

  // One line per derived quantity, for --check and the start of a run.
  std::string summary() const;

private:
  ModelUnits u_;
  double dx_, dt_, tau_;
};

} // namespace hf::lbm
