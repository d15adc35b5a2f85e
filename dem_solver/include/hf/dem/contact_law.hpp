// Linear spring-dashpot normal contact with a tangential spring and Coulomb friction (Cundall &
// Strack 1979), per unit thickness.
#pragma once
#include <cstdint>
#include <vector>

#include "hf/dem/particles.hpp"

namespace hf::dem {

// Stiffness is either given (kn) or derived from a contact modulus E_c as kn = E_c A / L with
// A = 2 min(r_i, r_j) and L = r_i + r_j (the 2-D deformability form of Potyondy & Cundall 2004).
struct ContactLaw {
  double kn = 0.0; // normal stiffness (force per unit thickness per length); used if modulus == 0
  double modulus = 0.0;       // contact modulus E_c; when > 0 it replaces kn
  double ks_over_kn = 1.0;    // tangential / normal stiffness
  double damping_ratio = 0.0; // zeta of the normal dashpot: cn = 2 zeta sqrt(kn m*)
  double friction = 0.5;      // Coulomb coefficient mu; 0 makes the contact frictionless

  double normal_stiffness(double ri, double rj) const;
  // Throws UsageError naming the parameter that is out of range.
  void validate() const;
};

// One candidate pair of the Verlet list (i < j), with its per-pair constants and the tangential
// spring's history xi (relative tangential displacement of j's contact point against i's).
struct ContactPair {
  std::uint32_t i, j;
  double kn, ks, cn;
  double xi;
  double vn_prev; // normal relative velocity of the last step, 0 when apart (dissipation tally)
};

// Coulomb's limit on a tangential spring (Cundall & Strack 1979): given the spring's previous and
// trial elongation xi_old, xi and the normal force fn, returns the tangential force -ks xi capped
// at friction fn, sliding the spring back to the cap; `dissipated` gains the work of the slip.
inline double coulomb_limited(double ks, double xi_old, double& xi, double fn, double friction,
                              double& dissipated) {
  const double ft = -ks * xi;
  const double fmax = friction * (fn > 0.0 ? fn : 0.0);
  if (!(ft > fmax || ft < -fmax)) return ft;
  const double capped = ft > 0.0 ? fmax : -fmax;
  const double xi_capped = ks > 0.0 ? -capped / ks : 0.0;
  // Work of the step's mean tangential force over the slip (trapezoid, as the two half kicks).
  dissipated += 0.5 * ks * (xi_old + xi_capped) * (xi - xi_capped);
  xi = xi_capped;
  return capped;
}

// Adds the contact forces of all touching pairs into p.fx, p.fy, p.tq; each pair once. The
// relative velocity is the mid-step one of velocity Verlet, so xi grows by the true relative
// tangential displacement of the step. Returns the energy dissipated by dashpots and sliding.
double add_contact_forces(std::vector<ContactPair>& pairs, Particles& p, double friction,
                          double dt);

// Energy stored in the contact springs: kn delta^2 / 2 + ks xi^2 / 2.
double contact_energy(const std::vector<ContactPair>& pairs, const Particles& p);

// Constants of a new pair from the law and the two discs.
ContactPair make_contact_pair(const ContactLaw& law, const Particles& p, std::uint32_t i,
                              std::uint32_t j);

} // namespace hf::dem
