// Triangular lattice of bonded equal discs pulled in uniaxial tension: Young's modulus and
// Poisson's ratio against REFERENCES.md, E = 2 sqrt(3) kn (kn + ks) / (3 kn + ks),
// nu = (kn - ks) / (3 kn + ks) (per unit thickness). Tolerance: 1 % (issue 4).
#include <gtest/gtest.h>

#include <cmath>

#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

struct Elastic {
  double young, poisson;
};

// Least-squares slope of v against u over the selected points.
double slope(const std::vector<double>& u, const std::vector<double>& v) {
  const double n = static_cast<double>(u.size());
  double su = 0, sv = 0, suu = 0, suv = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    su += u[k];
    sv += v[k];
    suu += u[k] * u[k];
    suv += u[k] * v[k];
  }
  return (n * suv - su * sv) / (n * suu - su * su);
}

Elastic pull(double ks_over_kn) {
  const int nx = 40, ny = 12;
  const double r = 0.5, strain = 1e-4;
  const Packing lattice = triangular_lattice(nx, ny, r);
  Particles p = Particles::from_discs(lattice.x, lattice.y, lattice.r, 1.0);
  const double x_left = r, x_right = 2.0 * r * (nx - 1) + r;
  // The first and last disc of every row carry the load: x held, y and rotation free.
  for (int j = 0; j < ny; ++j) {
    const std::size_t first = static_cast<std::size_t>(j * nx), last = first + nx - 1;
    p.fixed[first] = kFixX;
    p.fixed[last] = kFixX;
  }
  for (std::size_t i = 0; i < p.size(); ++i) p.x[i] += strain * (p.x[i] - x_left);
  // Bonds are made after the stretch would leave them unstressed, so make them first.
  ContactLaw law;
  law.kn = 1000.0;
  law.friction = 0.0;
  SimulationParams prm;
  prm.local_damping = 0.7;
  BondParams bp;
  bp.modulus = 1000.0; // kn = E A / L = E lambda for equal discs
  bp.lambda = 1.0;
  bp.ks_over_kn = ks_over_kn;
  bp.tensile_strength = bp.shear_strength = 1e30;
  Particles rest = Particles::from_discs(lattice.x, lattice.y, lattice.r, 1.0);
  std::vector<Bond> bonds = make_bonds(rest, bp, 1e-6);
  System sys(std::move(p), law, prm);
  sys.set_bonds(bonds);
  sys.step(40000);
  const Particles& q = sys.particles();

  // Stress from the bonds crossing the middle cut. The lattice is periodic in y with period
  // sqrt(3) r; ny rows span ny - 1 periods when the outer rows' horizontal bonds count half (the
  // diagonals between rows carry force once ks > 0, so counting whole rows would be off by one
  // half-period per free edge).
  const double x_cut = 0.5 * (x_left + x_right) + 0.5 * r;
  double force = 0.0;
  for (const Bond& b : sys.bonds()) {
    const double xi = q.x[b.i], xj = q.x[b.j];
    if ((xi - x_cut) * (xj - x_cut) >= 0.0) continue;
    const BondState s = bond_state(b, q);
    const double dx = xj - xi, dy = q.y[b.j] - q.y[b.i], d = std::hypot(dx, dy);
    const double nx_ = dx / d, ny_ = dy / d;
    // x-force on j (fn n - fs L/d t, t = (-ny, nx)), turned to the force on the right-hand disc.
    const double fjx = s.fn * nx_ + s.fs * (q.r[b.i] + q.r[b.j]) / d * ny_;
    const double on_right = xj > xi ? fjx : -fjx;
    const bool edge_row = std::abs(dy) < 0.1 * r &&
                          (lattice.y[b.i] < 2.0 * r || lattice.y[b.i] > lattice.y.back() - r);
    force += edge_row ? 0.5 * on_right : on_right;
  }
  const double height = (ny - 1) * std::sqrt(3.0) * r;
  const double sigma = -force / height; // tension pulls the right-hand discs back
  // Strains from the middle third: the corners of the loaded ends disturb the affine field
  // locally (Saint-Venant), the free edges do not.
  std::vector<double> x, ux, y, uy;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double x0 = lattice.x[i], y0 = lattice.y[i];
    if (std::abs(x0 - 0.5 * (x_left + x_right)) > (x_right - x_left) / 6.0) continue;
    x.push_back(x0);
    ux.push_back(q.x[i] - x0);
    y.push_back(y0);
    uy.push_back(q.y[i] - y0);
  }
  const double exx = slope(x, ux), eyy = slope(y, uy);
  return {sigma / exx, -eyy / exx};
}

void check(double ks_over_kn) {
  const double kn = 1000.0, ks = ks_over_kn * kn;
  const double e_ref = 2.0 * std::sqrt(3.0) * kn * (kn + ks) / (3.0 * kn + ks);
  const double nu_ref = (kn - ks) / (3.0 * kn + ks);
  const Elastic e = pull(ks_over_kn);
  std::printf("ks/kn %.2f: E = %.4f (ref %.4f, rel err %.2e), nu = %.5f (ref %.5f, rel err %.2e)\n",
              ks_over_kn, e.young, e_ref, std::abs(e.young / e_ref - 1.0), e.poisson, nu_ref,
              std::abs(e.poisson / nu_ref - 1.0));
  EXPECT_NEAR(e.young / e_ref, 1.0, 0.01);
  EXPECT_NEAR(e.poisson / nu_ref, 1.0, 0.01);
}

TEST(TriangularLattice, NormalSpringsOnly) {
  check(0.0);
}
TEST(TriangularLattice, WithShearSprings) {
  check(0.5);
}

} // namespace
} // namespace hf::dem
