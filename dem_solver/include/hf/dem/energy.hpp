// Energy budget of a DEM run. With no damping, no breakage and no external work the total is
// conserved (REFERENCES.md, Energy); in general balance() stays constant.
#pragma once
#include <cstdint>

namespace hf::dem {

struct EnergyBudget {
  double kinetic = 0.0;       // sum m v^2 / 2
  double rotational = 0.0;    // sum I omega^2 / 2
  double bond = 0.0;          // stored in intact bonds
  double contact = 0.0;       // stored in contact springs, walls included
  double dissipated = 0.0;    // dashpots, sliding friction and local damping, since start
  double released = 0.0;      // stored energy of the bonds that broke, since start
  // Stored by the contacts that took over broken bonds, as they formed: a bond that breaks while
  // its discs overlap releases all it held, and the contact then holds kn delta^2 / 2 anew.
  double formed = 0.0;
  double external_work = 0.0; // work of fluid forces, moving walls and prescribed motion

  double total() const { return kinetic + rotational + bond + contact; }
  double balance() const { return total() + dissipated + released - formed - external_work; }
};

struct EnergySample {
  double time;
  std::int64_t step;
  EnergyBudget energy;
  std::int64_t broken_bonds;
};

} // namespace hf::dem
