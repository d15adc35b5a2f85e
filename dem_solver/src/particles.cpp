#include "hf/dem/particles.hpp"

#include <algorithm>
#include <cmath>

#include "hf/errors.hpp"
#include "hf/number_text.hpp"

namespace hf::dem {

void Particles::add(double px, double py, double radius, double rho) {
  if (!(radius > 0.0) || !(rho > 0.0))
    throw UsageError("particle radius and density must be positive (got r = " +
                     number_text(radius) + ", rho = " + number_text(rho) + ")");
  const double mass = rho * M_PI * radius * radius; // per unit thickness
  id.push_back(static_cast<std::int64_t>(x.size()));
  x.push_back(px);
  y.push_back(py);
  vx.push_back(0.0);
  vy.push_back(0.0);
  omega.push_back(0.0);
  theta.push_back(0.0);
  r.push_back(radius);
  m.push_back(mass);
  inertia.push_back(0.5 * mass * radius * radius);
  fx.push_back(0.0);
  fy.push_back(0.0);
  tq.push_back(0.0);
  fx_fluid.push_back(0.0);
  fy_fluid.push_back(0.0);
  tq_fluid.push_back(0.0);
  drag.push_back(0.0);
  drag_rotation.push_back(0.0);
  x0.push_back(px);
  y0.push_back(py);
  fixed.push_back(0);
}

Particles Particles::from_discs(const std::vector<double>& px, const std::vector<double>& py,
                                const std::vector<double>& radius, double rho) {
  if (px.size() != py.size() || px.size() != radius.size())
    throw UsageError("particle arrays differ in length");
  Particles p;
  for (std::size_t i = 0; i < px.size(); ++i) p.add(px[i], py[i], radius[i], rho);
  return p;
}

double Particles::min_radius() const {
  return r.empty() ? 0.0 : *std::min_element(r.begin(), r.end());
}

double Particles::max_radius() const {
  return r.empty() ? 0.0 : *std::max_element(r.begin(), r.end());
}

} // namespace hf::dem
