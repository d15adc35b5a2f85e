// Brittle elastic bonds: the 2-D beam of REFERENCES.md per unit thickness (axial, shear, bending),
// breaking by the tensile and shear criteria of Potyondy & Cundall (2004).
#pragma once
#include <cstdint>
#include <vector>

#include "hf/dem/fracture_events.hpp"
#include "hf/dem/particles.hpp"

namespace hf::dem {

// Bond radius R = lambda min(r_i, r_j), A = 2R, I = (2R)^3 / 12, L = r_i + r_j;
// kn = E A / L, ks = ks_over_kn kn, kb = E I / L.
struct BondParams {
  double modulus = 0.0;          // bond Young's modulus E
  double ks_over_kn = 0.5;       // shear / axial stiffness
  double lambda = 1.0;           // bond radius multiplier
  double tensile_strength = 0.0; // sigma_t; break when -F_n / A + |M| R / I > sigma_t
  double shear_strength = 0.0;   // tau_s; break when |F_s| / A > tau_s
  void validate() const;
};

// One intact bond. Rest state captured at set-up, so a fresh bond carries no force; the forces
// derive from one potential (total formulation), so an undamped bonded system conserves energy.
// While intact the pair has no contact: the beam carries compression too.
struct Bond {
  std::uint32_t i, j;
  double kn, ks, kb;
  double radius;             // R
  double d0;                 // rest distance of the centres
  double n0x, n0y;           // rest direction i -> j
  double theta0_i, theta0_j; // rotations at set-up
  double tensile_strength, shear_strength;
};

// Current internal forces of a bond.
struct BondState {
  double fn; // axial, compression positive
  double fs; // shear, ks times the relative tangential displacement of the contact points
  double m;  // bending moment
  double energy;
  double tensile_stress; // -F_n / A + |M| R / I
  double shear_stress;   // |F_s| / A
};

// Bonds between all pairs whose gap r_ij - r_i - r_j is below gap_tolerance min(r_i, r_j).
std::vector<Bond> make_bonds(const Particles& p, const BondParams& params, double gap_tolerance);

// A bond between particles i and j in their present state.
Bond make_bond(const Particles& p, const BondParams& params, std::uint32_t i, std::uint32_t j);

BondState bond_state(const Bond& b, const Particles& p);

// Adds bond forces into p.fx, p.fy, p.tq; breaks bonds past their strength, removing them from
// `bonds` (order kept) and appending an event each. Returns the energy released by the breaks.
double add_bond_forces(std::vector<Bond>& bonds, Particles& p, double time,
                       std::vector<FractureEvent>& events);

double bond_energy(const std::vector<Bond>& bonds, const Particles& p);

} // namespace hf::dem
