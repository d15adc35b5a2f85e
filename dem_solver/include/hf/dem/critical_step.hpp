// Critical time step of velocity Verlet, omega_max dt < 2 (REFERENCES.md, Explicit stability),
// omega_max^2 being the largest eigenvalue of M^-1/2 K M^-1/2 over the x, y and rotation of every
// disc, K holding every bond (axial, shear, bending), every candidate contact of the Verlet list
// (touching or not) and every wall contact. It is estimated by power iteration (a Rayleigh
// quotient, converging from below) and bounded by Gershgorin's theorem (from above, a guaranteed
// safe step but about 1.5 times too small for packings). Both also cover a contact still to form
// between two of the lightest discs. Exact for two equal discs on one spring: sqrt(2) sqrt(m / k).
// A dashpot of damping ratio zeta lowers both by sqrt(1 + zeta^2) - zeta.
#pragma once
#include <vector>

#include "hf/dem/bonds.hpp"
#include "hf/dem/contact_law.hpp"
#include "hf/dem/particles.hpp"
#include "hf/dem/walls.hpp"

namespace hf::dem {

struct StabilityInputs {
  const Particles* particles;
  const std::vector<Bond>* bonds;
  const std::vector<ContactPair>* pairs;
  const std::vector<Wall>* walls;
  const std::vector<std::vector<WallContact>>* wall_contacts;
  const ContactLaw* law;
};

struct StabilityEstimate {
  double critical;   // 2 / omega_max from the power-iteration estimate
  double guaranteed; // 2 / omega_max from the Gershgorin bound, <= critical
};

StabilityEstimate estimate_critical_step(const StabilityInputs& in);

} // namespace hf::dem
