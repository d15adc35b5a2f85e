// Unit conversion: nu = c_s^2 (tau - 1/2) dt with c_s^2 = dx^2 / (3 dt^2).
#include "hf/lbm/units.hpp"
#include "hf/lbm/d2q9.hpp"

#include "hf/errors.hpp"
#include "hf/number_text.hpp"

#include <cmath>
#include <sstream>

namespace hf::lbm {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw UsageError("lbm units: " + what);
}

} // namespace

UnitConverter::UnitConverter(const ModelUnits& u) : u_(u) {
  require(std::isfinite(u.dx) && u.dx > 0.0, "dx must be positive (got " + number_text(u.dx) + ")");
  require(std::isfinite(u.nu) && u.nu > 0.0, "nu must be positive (got " + number_text(u.nu) + ")");
  require(std::isfinite(u.rho) && u.rho > 0.0,
          "rho must be positive (got " + number_text(u.rho) + ")");
  require((u.dt > 0.0) != (u.tau > 0.0), "give exactly one of dt and tau");
  require(std::isfinite(u.velocity) && u.velocity >= 0.0, "velocity must be non-negative");
  require(std::isfinite(u.length) && u.length >= 0.0, "length must be non-negative");
  dx_ = u.dx;
  if (u.dt > 0.0) {
    require(std::isfinite(u.dt), "dt must be finite");
    dt_ = u.dt;
    tau_ = 0.5 + 3.0 * u.nu * u.dt / (u.dx * u.dx);
  } else {
    require(std::isfinite(u.tau), "tau must be finite");
    tau_ = u.tau;
    require(tau_ > 0.5, "tau must be greater than 1/2 (got " + number_text(tau_) + ")");
    dt_ = (tau_ - 0.5) * u.dx * u.dx / (3.0 * u.nu);
  }
  require(tau_ >= u.tau_min, "tau = " + number_text(tau_) + " is below the limit " +
                                 number_text(u.tau_min) +
                                 " (too close to 1/2): raise dt or the viscosity, or refine less");
  // What lowers it depends on what the case holds fixed: Mach = u dt sqrt(3) / dx, and at a given
  // tau dt goes as dx^2, so Mach as (tau - 1/2) dx.
  require(mach() <= u.mach_max, "lattice Mach number " + number_text(mach()) +
                                    " exceeds the limit " + number_text(u.mach_max) +
                                    (u.dt > 0.0 ? ": reduce dt"
                                                : ": lower tau or refine dx (at a given tau the "
                                                  "Mach number goes as dx)"));
}

double UnitConverter::mach() const {
  return d2q9::mach_number(velocity_lattice());
}

std::string UnitConverter::summary() const {
  std::ostringstream s;
  s << "dx = " << dx_ << "\n"
    << "dt = " << dt_ << "\n"
    << "tau = " << tau_ << "\n"
    << "nu (lattice) = " << nu_lattice() << "\n"
    << "u (lattice) = " << velocity_lattice() << "\n"
    << "Mach = " << mach() << " (limit " << u_.mach_max << ")\n"
    << "Reynolds = " << reynolds() << "\n"
    << "sound speed (model) = " << dx_ / (dt_ * std::sqrt(3.0)) << "\n";
  return s.str();
}

} // namespace hf::lbm
