#include "hf/dem/critical_step.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>

namespace hf::dem {

namespace {

// K = sum of rank-one terms k g g^T over the x, y, rotation of the discs, scaled by M^-1/2.
class StiffnessTerms {
public:
  explicit StiffnessTerms(const Particles& p) : scale_(3 * p.size()) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      // A fixed degree of freedom does not move: infinite mass.
      scale_[3 * i] = (p.fixed[i] & kFixX) ? 0.0 : 1.0 / std::sqrt(p.m[i]);
      scale_[3 * i + 1] = (p.fixed[i] & kFixY) ? 0.0 : 1.0 / std::sqrt(p.m[i]);
      scale_[3 * i + 2] = (p.fixed[i] & kFixRotation) ? 0.0 : 1.0 / std::sqrt(p.inertia[i]);
    }
  }

  // Normal, tangential and bending springs between i and j along unit n (i -> j).
  void add_pair(std::size_t i, std::size_t j, double kn, double ks, double kb, double nx, double ny,
                double ri, double rj) {
    add(kn, {3 * i, 3 * i + 1, 3 * j, 3 * j + 1}, {-nx, -ny, nx, ny});
    if (ks > 0.0) {
      add(ks, {3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2},
          {ny, -nx, -ri, -ny, nx, -rj});
    }
    if (kb > 0.0) add(kb, {3 * i + 2, 3 * j + 2}, {-1.0, 1.0});
  }

  void add_wall(std::size_t i, double kn, double ks, double nx, double ny, double ri) {
    add(kn, {3 * i, 3 * i + 1}, {nx, ny});
    if (ks > 0.0) add(ks, {3 * i, 3 * i + 1, 3 * i + 2}, {-ny, nx, -ri});
  }

  // Gershgorin: the largest absolute row sum bounds the largest eigenvalue from above.
  double gershgorin() const {
    std::vector<double> rows(scale_.size(), 0.0);
    for (const Term& t : terms_) {
      double s = 0.0;
      for (int a = 0; a < t.n; ++a) s += std::abs(t.g[a]);
      for (int a = 0; a < t.n; ++a) rows[t.dof[a]] += t.k * std::abs(t.g[a]) * s;
    }
    return rows.empty() ? 0.0 : *std::max_element(rows.begin(), rows.end());
  }

  // Power iteration's Rayleigh quotient: approaches the largest eigenvalue from below.
  double power_iteration(int max_iterations, double tolerance) const {
    const std::size_t n = scale_.size();
    std::vector<double> x(n), y(n);
    // A fixed, sign-alternating start excites the stiff, short-wavelength modes.
    for (std::size_t a = 0; a < n; ++a)
      x[a] = scale_[a] > 0.0 ? std::sin(12.9898 * static_cast<double>(a) + 1.0) : 0.0;
    double lambda = 0.0;
    for (int it = 0; it < max_iterations; ++it) {
      std::fill(y.begin(), y.end(), 0.0);
      for (const Term& t : terms_) {
        double s = 0.0;
        for (int a = 0; a < t.n; ++a) s += t.g[a] * x[t.dof[a]];
        for (int a = 0; a < t.n; ++a) y[t.dof[a]] += t.k * t.g[a] * s;
      }
      double xy = 0.0, xx = 0.0, yy = 0.0;
      for (std::size_t a = 0; a < n; ++a) {
        xy += x[a] * y[a];
        xx += x[a] * x[a];
        yy += y[a] * y[a];
      }
      if (!(xx > 0.0) || !(yy > 0.0)) return lambda;
      const double next = xy / xx;
      const double inv = 1.0 / std::sqrt(yy);
      for (std::size_t a = 0; a < n; ++a) x[a] = y[a] * inv;
      if (it > 20 && std::abs(next - lambda) < tolerance * next) return next;
      lambda = next;
    }
    return lambda;
  }

private:
  struct Term {
    double k;
    std::size_t dof[6];
    double g[6]; // already scaled by M^-1/2
    int n;
  };

  void add(double k, std::initializer_list<std::size_t> dof, std::initializer_list<double> g) {
    Term t{k, {}, {}, 0};
    auto d = dof.begin();
    for (auto v = g.begin(); v != g.end(); ++v, ++d) {
      const double scaled = *v * scale_[*d];
      if (scaled == 0.0) continue;
      t.dof[t.n] = *d;
      t.g[t.n] = scaled;
      ++t.n;
    }
    if (t.n > 0 && k > 0.0) terms_.push_back(t);
  }

  std::vector<double> scale_;
  std::vector<Term> terms_;
};

// Stability limit of a damped oscillator under velocity Verlet: 2 / omega (sqrt(1 + z^2) - z).
double damping_factor(double zeta) {
  return std::sqrt(1.0 + zeta * zeta) - zeta;
}

} // namespace

StabilityEstimate estimate_critical_step(const StabilityInputs& in) {
  const Particles& p = *in.particles;
  const double inf = std::numeric_limits<double>::infinity();
  if (p.size() == 0) return {inf, inf};
  StiffnessTerms terms(p);
  for (const Bond& b : *in.bonds) {
    const double dx = p.x[b.j] - p.x[b.i], dy = p.y[b.j] - p.y[b.i];
    const double d = std::hypot(dx, dy);
    terms.add_pair(b.i, b.j, b.kn, b.ks, b.kb, dx / d, dy / d, p.r[b.i], p.r[b.j]);
  }
  for (const ContactPair& c : *in.pairs) {
    const double dx = p.x[c.j] - p.x[c.i], dy = p.y[c.j] - p.y[c.i];
    const double d = std::hypot(dx, dy);
    terms.add_pair(c.i, c.j, c.kn, c.ks, 0.0, dx / d, dy / d, p.r[c.i], p.r[c.j]);
  }
  for (std::size_t w = 0; w < in.walls->size(); ++w) {
    const Wall& wall = (*in.walls)[w];
    for (const WallContact& c : (*in.wall_contacts)[w])
      terms.add_wall(c.i, c.kn, c.ks, wall.nx, wall.ny, p.r[c.i]);
  }
  // A contact still to form between two of the lightest discs, exactly: relative normal motion
  // 2 kn / m, relative tangential motion with rotation ks (2 / m + 2 r^2 / I) = 6 ks / m.
  const std::size_t light =
      static_cast<std::size_t>(std::min_element(p.m.begin(), p.m.end()) - p.m.begin());
  const double kn = in.law->normal_stiffness(p.r[light], p.r[light]);
  double to_form = std::max(2.0 * kn, 6.0 * kn * in.law->ks_over_kn) / p.m[light];
  // A wall contact still to form by the lightest disc: normal kn_w / m, tangential with rotation
  // ks_w (1 / m + r^2 / I) = 3 ks_w / m. Only a wall stiffer than the contact law outruns the
  // pair above; without it a pile falling onto stiff walls blew up at half the critical step.
  for (const Wall& wall : *in.walls) {
    const double kw = wall.kn > 0.0 ? wall.kn : kn;
    to_form = std::max(to_form, std::max(kw, 3.0 * kw * in.law->ks_over_kn) / p.m[light]);
  }

  const double bound = std::max(terms.gershgorin(), to_form);
  const double estimate = std::min(bound, std::max(terms.power_iteration(2000, 1e-7), to_form));
  const double f = damping_factor(in.law->damping_ratio);
  return {estimate > 0.0 ? 2.0 / std::sqrt(estimate) * f : inf,
          bound > 0.0 ? 2.0 / std::sqrt(bound) * f : inf};
}

} // namespace hf::dem
