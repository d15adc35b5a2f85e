// The reference scene as a rock: the bonded packing around the hole, the borehole pressure raised
// slowly as a radial force p 2 r on the discs lining the hole (the fluid's stand-in), the four
// walls fixed and frictionless. Expected (REFERENCES.md, the seed's scene; the seed's Fig. 4): the
// first bonds break at the borehole wall, and tensile breaks dominate while the crack starts.
// Checks: the first 5 events lie within 2 r_max of the hole wall; more than half of the first 20
// are tensile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

TEST(BoreholeScene, CracksStartAtTheHoleInTension) {
  const PackingParams pp = borehole_rock_params();
  const Packing pk = generate_packing(pp);
  ContactLaw law;
  law.modulus = 1.0e4;
  law.ks_over_kn = 0.5;
  law.damping_ratio = 0.1;
  law.friction = 0.5;
  SimulationParams prm;
  prm.local_damping = 0.3;
  System sys(Particles::from_discs(pk.x, pk.y, pk.r, 2.6), law, prm);
  BondParams bp;
  bp.modulus = 1.0e4;
  bp.ks_over_kn = 0.5;
  bp.tensile_strength = 10.0;
  bp.shear_strength = 30.0;
  sys.bond_close_pairs(bp, 1e-3);
  auto wall = [](double px, double py, double nx, double ny) {
    Wall w;
    w.px = px;
    w.py = py;
    w.nx = nx;
    w.ny = ny;
    return w;
  };
  sys.add_wall(wall(0.0, 0.0, 0.0, 1.0));
  sys.add_wall(wall(0.0, pp.height, 0.0, -1.0));
  sys.add_wall(wall(0.0, 0.0, 1.0, 0.0));
  sys.add_wall(wall(pp.width, 0.0, -1.0, 0.0));
  std::vector<std::size_t> lining;
  for (std::size_t i = 0; i < pk.x.size(); ++i)
    if (std::hypot(pk.x[i] - pp.hole_x, pk.y[i] - pp.hole_y) < pp.hole_radius + 2.0 * pk.r[i])
      lining.push_back(i);
  double pressure = 0.0;
  while (sys.broken_bonds() < 20 && pressure < 200.0) {
    pressure += 0.05;
    Particles& p = sys.particles();
    for (std::size_t i : lining) {
      const double dx = p.x[i] - pp.hole_x, dy = p.y[i] - pp.hole_y, d = std::hypot(dx, dy);
      p.fx_fluid[i] = pressure * 2.0 * p.r[i] * dx / d;
      p.fy_fluid[i] = pressure * 2.0 * p.r[i] * dy / d;
    }
    sys.step(100);
  }
  ASSERT_GE(sys.broken_bonds(), 20);
  int tensile = 0;
  double first_farthest = 0.0, all_farthest = 0.0;
  for (std::size_t k = 0; k < 20; ++k) {
    const FractureEvent& e = sys.fracture_events()[k];
    tensile += e.mode == FractureMode::Tensile;
    const double from_wall = std::hypot(e.x - pp.hole_x, e.y - pp.hole_y) - pp.hole_radius;
    if (k < 5) first_farthest = std::max(first_farthest, from_wall);
    all_farthest = std::max(all_farthest, from_wall);
  }
  std::printf("first 20 breaks by p = %.2f after %lld steps: %d tensile; the first 5 within %.3f "
              "of the hole wall, all 20 within %.3f\n",
              pressure, static_cast<long long>(sys.step_count()), tensile, first_farthest,
              all_farthest);
  EXPECT_GT(tensile, 10);
  EXPECT_LT(first_farthest, 2.0 * pp.r_max);
}

} // namespace
} // namespace hf::dem
