// Bad parameters are refused with hf::UsageError naming the parameter (exit code 2 upstream).
#include <gtest/gtest.h>

#include <string>

#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"
#include "hf/errors.hpp"

namespace hf::dem {
namespace {

template <class F> void expect_refused(F f, const std::string& name) {
  try {
    f();
    FAIL() << "accepted a bad " << name;
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

Particles one_disc() {
  Particles p;
  p.add(0.0, 0.0, 1.0, 1.0);
  return p;
}

TEST(Params, ContactLaw) {
  ContactLaw law;
  expect_refused([&] { System(one_disc(), law); }, "kn");
  law.kn = 1.0;
  law.damping_ratio = 1.5;
  expect_refused([&] { System(one_disc(), law); }, "damping_ratio");
  law.damping_ratio = 0.0;
  law.friction = -1.0;
  expect_refused([&] { System(one_disc(), law); }, "friction");
}

TEST(Params, Simulation) {
  ContactLaw law;
  law.kn = 1.0;
  SimulationParams prm;
  prm.safety_factor = 1.5;
  expect_refused([&] { System(one_disc(), law, prm); }, "safety_factor");
  prm = SimulationParams{};
  prm.local_damping = 1.0;
  expect_refused([&] { System(one_disc(), law, prm); }, "local_damping");
}

TEST(Params, Bonds) {
  BondParams bp;
  bp.modulus = 1.0;
  bp.tensile_strength = 1.0;
  bp.shear_strength = 1.0;
  bp.lambda = 2.0;
  expect_refused([&] { bp.validate(); }, "lambda");
  bp.lambda = 1.0;
  bp.shear_strength = 0.0;
  expect_refused([&] { bp.validate(); }, "shear_strength");
}

TEST(Params, Particles) {
  Particles p;
  expect_refused([&] { p.add(0.0, 0.0, -1.0, 1.0); }, "radius");
}

TEST(Params, Packing) {
  PackingParams pp = borehole_rock_params();
  pp.r_min = 2.0;
  expect_refused([&] { generate_packing(pp); }, "r_min");
}

} // namespace
} // namespace hf::dem
