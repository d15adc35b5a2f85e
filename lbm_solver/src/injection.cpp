// Injection by the source term of the seed's Eq. 7: at the region's fluid nodes
// Delta f_a = beta f_a, so the region's pressure rises by Delta p = c_s^2 sum_a Delta f_a.
#include "hf/lbm/lattice.hpp"

#include "hf/errors.hpp"
#include "hf/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace hf::lbm {

template <typename T> void Lattice<T>::set_injection(const Injection& inj) {
  if (inj.mode != InjectionMode::None) {
    auto require = [](bool ok, const std::string& what) {
      if (!ok) throw UsageError("lbm: injection " + what);
    };
    require(std::isfinite(inj.x) && std::isfinite(inj.y) && inj.x >= 0.0 && inj.x <= nx_ &&
                inj.y >= 0.0 && inj.y <= ny_,
            "centre outside the domain");
    require(std::isfinite(inj.radius) && inj.radius > 0.0, "radius must be positive");
    require(std::isfinite(inj.rate) && inj.rate >= 0.0, "rate must be non-negative");
    require(inj.mode != InjectionMode::PressureRamp || std::isfinite(inj.ceiling),
            "ceiling must be finite");
  }
  injection_ = inj;
  pores_dirty_ = true; // the region is a source
  region_.clear();
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const double dx = i + 0.5 - inj.x, dy = j + 0.5 - inj.y;
      if (dx * dx + dy * dy <= inj.radius * inj.radius)
        region_.push_back(static_cast<std::int32_t>(index(i, j)));
    }
  if (inj.mode != InjectionMode::None && region_.empty())
    throw UsageError("lbm: injection radius " + number_text(inj.radius) +
                     " contains no lattice node");
  ramp_start_ = region_pressure();
  ramp_step0_ = step_;
}

template <typename T> typename Lattice<T>::RegionMass Lattice<T>::region_mass() const {
  using namespace d2q9;
  const T* fa[q];
  for (int a = 0; a < q; ++a) fa[a] = f(a);
  RegionMass r;
  for (const std::int32_t node : region_) {
    if (kind_[static_cast<std::size_t>(node)] != static_cast<std::uint8_t>(NodeKind::Fluid))
      continue;
    double rho = 0.0;
    for (int a = 0; a < q; ++a) rho += fa[a][static_cast<std::size_t>(node)];
    r.mass += rho;
    ++r.nodes;
  }
  return r;
}

template <typename T> double Lattice<T>::region_pressure() const {
  const RegionMass r = region_mass();
  return r.nodes > 0 ? d2q9::cs2 * r.mass / double(r.nodes) : d2q9::cs2 * params_.rho0;
}

template <typename T> void Lattice<T>::inject() {
  using namespace d2q9;
  if (injection_.mode == InjectionMode::None) return;
  const auto [mass, count] = region_mass();
  if (count == 0 || mass <= 0.0) return;
  // beta = Delta p / (c_s^2 rho), one value for the whole region.
  double added;
  if (injection_.mode == InjectionMode::PressureRamp) {
    const double elapsed = double(step_ + 1 - ramp_step0_);
    const double target = std::min(injection_.ceiling, ramp_start_ + injection_.rate * elapsed);
    added = std::max(0.0, target / cs2 * double(count) - mass);
  } else {
    added = injection_.rate;
  }
  // The source must not push the region past what T holds (the bulk pass would only see it at the
  // next step, after an output could have written it).
  const double peak = (mass + added) / double(count);
  if (!(peak < 0.01 * double(std::numeric_limits<T>::max()))) {
    std::ostringstream msg;
    msg << "lbm: unstable at step " << step_ << ": the injection of " << added
        << " per step would overflow the density in its region (mean " << peak
        << " in lattice units); lower the injection rate ([lbm.injection] rate)";
    throw RunError(msg.str());
  }
  // The seed's Eq. 7, Delta f_a = beta f_a: it adds mass beta rho and, with it, momentum beta j,
  // which is nothing where the region's fluid is at rest (the borehole's centre; REFERENCES.md
  // counts no momentum) and keeps u = j / rho unchanged everywhere.
  const T scale = T(1.0 + added / mass);
  T* fa[q];
  for (int a = 0; a < q; ++a) fa[a] = f(a);
  for (const std::int32_t node : region_) {
    if (kind_[static_cast<std::size_t>(node)] != static_cast<std::uint8_t>(NodeKind::Fluid))
      continue;
    for (int a = 0; a < q; ++a) fa[a][static_cast<std::size_t>(node)] *= scale;
    density_[static_cast<std::size_t>(node)] *= scale;
  }
  injected_mass_ += added;
}

template void Lattice<float>::set_injection(const Injection&);
template void Lattice<double>::set_injection(const Injection&);
template double Lattice<float>::region_pressure() const;
template double Lattice<double>::region_pressure() const;
template Lattice<float>::RegionMass Lattice<float>::region_mass() const;
template Lattice<double>::RegionMass Lattice<double>::region_mass() const;
template void Lattice<float>::inject();
template void Lattice<double>::inject();

} // namespace hf::lbm
