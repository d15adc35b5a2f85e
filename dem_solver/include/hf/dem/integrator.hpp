// Velocity Verlet for discs with optional local non-viscous damping (Cundall 1987): each force
// component is reduced by alpha |F| against the velocity. A disc that feels no force is not
// slowed, but the damping acts on each disc's own velocity, not on its motion relative to its
// neighbours: a fragment that moves or spins while its bonds carry forces (a vibration, the
// centripetal load of a spin, the fluid's push) is braked as a whole. Meant for quasi-static
// loading; a run whose fragments' flight matters needs alpha = 0 (the energy budget counts
// what it takes in `dissipated`).
#pragma once
#include "hf/dem/particles.hpp"

namespace hf::dem {

// Work and dissipation of one half kick, accumulated by the caller.
struct KickTally {
  double damping = 0.0;         // energy removed by local damping
  double fluid_work = 0.0;      // work of the fluid force and torque
  double constraint_work = 0.0; // work of the reactions that hold fixed degrees of freedom
};

// v += (F + F_fluid) / m * half_dt on the free degrees of freedom; fixed ones keep their velocity.
void kick(Particles& p, double half_dt, double alpha, KickTally& tally);

// x += v dt, theta += omega dt. Returns the largest squared displacement from (x_ref, y_ref).
double drift(Particles& p, double dt, const double* x_ref, const double* y_ref);

} // namespace hf::dem
