// One bond loaded to failure: breaking force against the Potyondy & Cundall (2004) criteria of
// REFERENCES.md (tension -F_n / A + |M| R / I > sigma_t, shear |F_s| / A > tau_s), the mode label,
// and the released energy against the stored energy. Tolerance: 0.5 % on the force (issue 4).
#include <gtest/gtest.h>

#include <cmath>

#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

constexpr double kModulus = 1.0e4, kLambda = 0.8;

struct Pull {
  double max_force = 0.0;     // largest reaction on the held disc before the break
  double max_moment = 0.0;    // largest reaction torque
  double energy_before = 0.0; // bond energy at the last step before the break
  std::vector<FractureEvent> events;
  EnergyBudget energy;
  Bond bond{};
};

// The two discs of `p` bonded (E = kModulus, lambda = kLambda, ks / kn = 0.4), steps of 1e-3.
System bonded_pair(Particles p, double sigma_t, double tau_s) {
  ContactLaw law;
  law.kn = 1.0e4;
  BondParams bp;
  bp.modulus = kModulus;
  bp.lambda = kLambda;
  bp.ks_over_kn = 0.4;
  bp.tensile_strength = sigma_t;
  bp.shear_strength = tau_s;
  SimulationParams prm;
  prm.time_step = 1e-3;
  System sys(std::move(p), law, prm);
  EXPECT_EQ(sys.bond_close_pairs(bp, 1e-6), 1u);
  return sys;
}

// Disc 0 held, disc 1 driven at (vx, vy, omega); both rotations prescribed.
Pull load(double vx, double vy, double omega, double sigma_t, double tau_s) {
  Particles p;
  p.add(0.0, 0.0, 1.0, 1.0);
  p.add(1.7, 0.0, 0.7, 1.0);
  p.fixed[0] = p.fixed[1] = kFixAll;
  p.vx[1] = vx;
  p.vy[1] = vy;
  p.omega[1] = omega;
  System sys = bonded_pair(std::move(p), sigma_t, tau_s);
  Pull out;
  out.bond = sys.bonds()[0];
  for (int s = 0; s < 200000 && sys.bonds().size() == 1; ++s) {
    out.energy_before = sys.energy().bond;
    sys.step();
    if (sys.bonds().empty()) break;
    const Particles& q = sys.particles();
    out.max_force = std::max(out.max_force, std::hypot(q.fx[0], q.fy[0]));
    out.max_moment = std::max(out.max_moment, std::abs(q.tq[0]));
  }
  out.events = sys.fracture_events();
  out.energy = sys.energy();
  return out;
}

double stored_energy(const Bond& b, const FractureEvent& e) {
  return 0.5 * (e.normal_force * e.normal_force / b.kn + e.shear_force * e.shear_force / b.ks +
                e.moment * e.moment / b.kb);
}

// Two equal discs r = 1 touching, bonded, both motions prescribed for `steps` of 1e-3; returns the
// bond energy and the held disc's reaction (fx, fy, torque) at the end.
struct Loaded {
  double energy, fx, fy, torque;
};
Loaded bend_or_shear(double vy, double omega, int steps) {
  Particles p;
  p.add(0.0, 0.0, 1.0, 1.0);
  p.add(2.0, 0.0, 1.0, 1.0);
  p.fixed[0] = p.fixed[1] = kFixAll;
  p.vy[1] = vy;
  p.omega[0] = -omega; // turned against each other, the contact point stays put: no shear
  p.omega[1] = omega;
  System sys = bonded_pair(std::move(p), 1e30, 1e30);
  sys.step(steps);
  const Particles& q = sys.particles();
  return {sys.energy().bond, q.fx[0], q.fy[0], q.tq[0]};
}

TEST(BondStiffness, BendingAndShearAreThoseOfTheBeam) {
  // REFERENCES.md, bonds: a beam of width 2 R (R = lambda min(r_i, r_j)), unit thickness and
  // length L = r_i + r_j: kb = E I / L with I = (2 R)^3 / 12, ks = (ks/kn) E A / L with A = 2 R.
  // Values from these formulas, not from the bond the code builds. Tolerance 1e-3: the turns and
  // offsets are 1e-4 of the sizes, so the geometry's own nonlinearity stays below it.
  const double radius = kLambda * 1.0, length = 2.0;
  const double kb = kModulus * std::pow(2.0 * radius, 3) / 12.0 / length;
  const double ks = 0.4 * kModulus * 2.0 * radius / length;
  const double theta = 2.0 * 1e-4; // the relative turn: 1e-4 each way, in 100 steps
  const Loaded bent = bend_or_shear(0.0, 1e-3, 100);
  std::printf("bending: moment %.6e (ref %.6e), energy %.6e (ref %.6e)\n", bent.torque, kb * theta,
              bent.energy, 0.5 * kb * theta * theta);
  EXPECT_NEAR(std::abs(bent.torque), kb * theta, 1e-3 * kb * theta);
  EXPECT_NEAR(bent.energy, 0.5 * kb * theta * theta, 1e-3 * 0.5 * kb * theta * theta);
  EXPECT_NEAR(std::hypot(bent.fx, bent.fy), 0.0, 1e-6 * kb * theta) << "bending alone";
  const double delta = 1e-4; // the offset across the bond, in 100 steps
  const Loaded sheared = bend_or_shear(1e-3, 0.0, 100);
  std::printf("shear: force %.6e (ref %.6e), energy %.6e (ref %.6e)\n", sheared.fy, ks * delta,
              sheared.energy, 0.5 * ks * delta * delta);
  EXPECT_NEAR(std::abs(sheared.fy), ks * delta, 1e-3 * ks * delta);
  EXPECT_NEAR(sheared.energy, 0.5 * ks * delta * delta, 1e-3 * 0.5 * ks * delta * delta);
}

TEST(BondBreakage, TensionBreaksAtTensileStrength) {
  const double sigma_t = 5.0;
  const Pull pull = load(1e-4, 0.0, 0.0, sigma_t, 1e3);
  ASSERT_EQ(pull.events.size(), 1u);
  const double area = 2.0 * kLambda * 0.7;
  const double f_ref = sigma_t * area; // M = 0: -F_n / A = sigma_t
  std::printf("tension: breaks at %.6f (ref %.6f, rel err %.2e), mode %s\n", pull.max_force, f_ref,
              std::abs(pull.max_force / f_ref - 1.0), to_string(pull.events[0].mode));
  EXPECT_NEAR(pull.max_force / f_ref, 1.0, 0.005);
  EXPECT_EQ(pull.events[0].mode, FractureMode::Tensile);
  EXPECT_EQ(pull.events[0].id_i, 0);
  EXPECT_EQ(pull.events[0].id_j, 1);
  // Released = stored: kn = E A / L, U = F^2 / (2 kn), and the bond energy a step before.
  const double length = 1.7;
  const double u_ref = f_ref * f_ref / (2.0 * kModulus * area / length);
  std::printf("tension: released %.6e, stored a step before %.6e, F^2/2kn %.6e\n",
              pull.events[0].energy, pull.energy_before, u_ref);
  EXPECT_NEAR(pull.events[0].energy / u_ref, 1.0, 0.005);
  EXPECT_NEAR(pull.events[0].energy / pull.energy_before, 1.0, 0.005);
  EXPECT_NEAR(pull.events[0].energy, stored_energy(pull.bond, pull.events[0]), 1e-15);
  EXPECT_DOUBLE_EQ(pull.energy.released, pull.events[0].energy);
  EXPECT_EQ(pull.energy.bond, 0.0);
  // The event sits in the gap between the discs, on the line of centres.
  EXPECT_NEAR(pull.events[0].x, 1.0, 1e-2);
  EXPECT_NEAR(pull.events[0].y, 0.0, 1e-12);
}

TEST(BondBreakage, ShearBreaksAtShearStrength) {
  const double tau_s = 5.0;
  const Pull pull = load(0.0, 1e-4, 0.0, 1e3, tau_s);
  ASSERT_EQ(pull.events.size(), 1u);
  const double area = 2.0 * kLambda * 0.7;
  const double f_ref = tau_s * area;
  std::printf("shear: breaks at %.6f (ref %.6f, rel err %.2e), mode %s\n", pull.max_force, f_ref,
              std::abs(pull.max_force / f_ref - 1.0), to_string(pull.events[0].mode));
  EXPECT_NEAR(pull.max_force / f_ref, 1.0, 0.005);
  EXPECT_EQ(pull.events[0].mode, FractureMode::Shear);
  EXPECT_NEAR(pull.events[0].energy / pull.energy_before, 1.0, 0.005);
  EXPECT_NEAR(pull.events[0].energy, stored_energy(pull.bond, pull.events[0]), 1e-15);
}

TEST(BondBreakage, BendingBreaksInTension) {
  const double sigma_t = 5.0;
  const Pull pull = load(0.0, 0.0, 1e-4, sigma_t, 1e3);
  ASSERT_EQ(pull.events.size(), 1u);
  const double radius = kLambda * 0.7;
  const double second_moment = std::pow(2.0 * radius, 3) / 12.0;
  const double m_ref = sigma_t * second_moment / radius; // |M| R / I = sigma_t
  // The held disc takes the bending moment and the lever arm of the shear force.
  const FractureEvent& e = pull.events[0];
  std::printf("bending: breaks at M = %.6f (ref %.6f, rel err %.2e), mode %s\n", std::abs(e.moment),
              m_ref, std::abs(std::abs(e.moment) / m_ref - 1.0), to_string(e.mode));
  EXPECT_EQ(e.mode, FractureMode::Tensile);
  EXPECT_NEAR(std::abs(e.moment) / m_ref, 1.0, 0.005);
  EXPECT_NEAR(e.energy, stored_energy(pull.bond, e), 1e-15);
}

// Two touching discs bonded, one pressed into the other and sheared (both held), in steps of dt
// (0: the stable one), until the bond breaks in shear.
System pressed_and_sheared(double dt) {
  Particles p;
  p.add(0.0, 0.0, 1.0, 1.0);
  p.add(2.0, 0.0, 1.0, 1.0);
  p.fixed[0] = p.fixed[1] = kFixAll;
  p.vx[1] = -0.2; // presses the pair
  p.vy[1] = 0.5;  // and shears the bond
  ContactLaw law;
  law.kn = 1.0e4;
  BondParams bp;
  bp.modulus = 1.0e4;
  bp.tensile_strength = 1e3;
  bp.shear_strength = 1.0;
  SimulationParams prm;
  prm.time_step = dt;
  System sys(std::move(p), law, prm);
  sys.bond_close_pairs(bp, 1e-6);
  return sys;
}

// Once broken, a pair pressed together interacts by ordinary contact.
TEST(BondBreakage, BrokenPairTurnsIntoContact) {
  System sys = pressed_and_sheared(0.0);
  while (sys.bonds().size() == 1 && sys.step_count() < 100000) sys.step();
  ASSERT_TRUE(sys.bonds().empty());
  EXPECT_EQ(sys.fracture_events()[0].mode, FractureMode::Shear);
  sys.step(50);
  EXPECT_EQ(sys.touching_pairs(), 1u);
  EXPECT_GT(sys.particles().fx[1], 0.0); // pushed away from disc 0
}

// A bond that breaks while its discs overlap releases all it held (REFERENCES.md, Energy: that
// is the event's energy), and the contact that takes over holds kn delta^2 / 2 anew: the budget
// books that in `formed`, so balance() does not jump at the break by the contact's energy, as it
// did (24 % of the event's energy here, up to half of what the breaks of a compressed specimen
// released). What is left is the integrator's: the break step's second half-kick has no force
// from the pair (the contact acts from the next step), an error of first order in the step.
struct CompressedBreak {
  double energy, normal_force, formed, jump; // jump: the balance's change over the break step
};

CompressedBreak break_in_compression(double dt) {
  System sys = pressed_and_sheared(dt);
  double before = sys.energy().balance();
  while (sys.step_count() < 1000000) {
    sys.step();
    if (sys.bonds().empty()) break;
    before = sys.energy().balance();
  }
  EXPECT_TRUE(sys.bonds().empty());
  const FractureEvent& e = sys.fracture_events().at(0);
  const EnergyBudget after = sys.energy();
  return {e.energy, e.normal_force, after.formed, after.balance() - before};
}

TEST(BondBreakage, ABondBrokenInCompressionKeepsTheBalance) {
  const CompressedBreak coarse = break_in_compression(1e-4), fine = break_in_compression(2.5e-5);
  for (const CompressedBreak& b : {coarse, fine})
    std::printf("break: energy %.6e, axial force %.4f, formed %.6e, balance change %.3e\n",
                b.energy, b.normal_force, b.formed, b.jump);
  ASSERT_GT(fine.normal_force, 0.0); // compressed
  EXPECT_GT(fine.formed, 0.1 * fine.energy);
  // First order: a quarter of the step, about a quarter of the change (measured 6.6e-5 and
  // 1.65e-5, 3 % of the event's energy at the finer step).
  EXPECT_LT(std::abs(fine.jump), std::abs(coarse.jump) / 3.0);
  EXPECT_LT(std::abs(fine.jump), 0.05 * fine.energy);
}

// A free bonded pair spinning as a rigid body carries no shear, at any angle: the line's rotation
// counts whole turns with its discs. Before, it jumped by 2 pi at half a turn, and the pair broke
// in shear there (at any spin rate) or, unbreakable, blew apart. Reference: an undamped system
// whose forces derive from one potential keeps its energy (REFERENCES.md, Energy); 1e-6 relative
// over three turns in steps of 1e-3 (measured: 4e-8).
TEST(BondRotation, ARigidlySpinningPairKeepsItsBondAndItsEnergy) {
  Particles p;
  p.add(0.0, 0.0, 1.0, 1.0);
  p.add(1.7, 0.0, 0.7, 1.0);
  const double omega = 0.5;
  const double xc = p.m[1] * 1.7 / (p.m[0] + p.m[1]); // the centre of mass, on the x axis
  for (int k = 0; k < 2; ++k) {
    p.vy[k] = omega * (p.x[k] - xc); // omega x (x - x_c)
    p.omega[k] = omega;
  }
  System sys = bonded_pair(std::move(p), 5.0, 5.0);
  const double e0 = sys.energy().total();
  double largest_shear = 0.0;
  const double three_turns = 3.0 * 2.0 * 3.14159265358979323846 / omega;
  while (sys.time() < three_turns && !sys.bonds().empty()) {
    sys.step();
    if (!sys.bonds().empty())
      largest_shear =
          std::max(largest_shear, bond_state(sys.bonds()[0], sys.particles()).shear_stress);
  }
  std::printf("three turns: %zu bonds, largest shear stress %.3e, energy %.9e of %.9e\n",
              sys.bonds().size(), largest_shear, sys.energy().total(), e0);
  ASSERT_EQ(sys.bonds().size(), 1u);
  // The spin stretches the bond a little, which slows the line's turn against the discs' own:
  // 0.0128 as measured, 0.26 % of the strength, against the 2 pi jump's break.
  EXPECT_LT(largest_shear, 0.05);
  EXPECT_NEAR(sys.energy().total() / e0, 1.0, 1e-6);
}

} // namespace
} // namespace hf::dem
