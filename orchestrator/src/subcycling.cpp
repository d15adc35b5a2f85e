#include "subcycling.hpp"
#include "hf/errors.hpp"
#include "hf/number_text.hpp"
#include <cmath>
#include <string>

namespace hf::orch {

Subcycling subcycle(double dt_lbm, std::int64_t lbm_steps_per_window, double dt_dem_stable,
                    double end_time, const std::string& end_time_at) {
  if (!(dt_lbm > 0) || !(dt_dem_stable > 0))
    throw UsageError("sub-cycling needs positive steps (LBM " + number_text(dt_lbm) +
                     ", stable DEM " + number_text(dt_dem_stable) + ")");
  if (lbm_steps_per_window < 1)
    throw UsageError("[coupling] lbm_steps_per_window must be at least 1");
  Subcycling s;
  s.lbm_steps = lbm_steps_per_window;
  s.dt_lbm = dt_lbm;
  s.dt_window = double(lbm_steps_per_window) * dt_lbm;
  // A DEM far stiffer than the lattice would need more steps a window than a count holds (and the
  // loop below would not end): refused, with both steps.
  const double dem_steps = std::ceil(s.dt_window / dt_dem_stable);
  if (!(dem_steps <= 1e9))
    throw UsageError("a coupling window of " + number_text(s.dt_window) + " (model time) needs " +
                     number_text(dem_steps) + " DEM steps of the stable " +
                     number_text(dt_dem_stable) +
                     ", more than 1e9: the DEM's contacts or bonds are far too stiff for the "
                     "lattice's step (check [dem.contact] kn and [dem.bonds] modulus)");
  s.dem_steps = std::max<std::int64_t>(1, std::int64_t(dem_steps));
  // Round-off in the division must not leave the imposed step above the stable one.
  while (s.dt_window / double(s.dem_steps) > dt_dem_stable) ++s.dem_steps;
  s.dt_dem = s.dt_window / double(s.dem_steps);
  const double windows = std::ceil(end_time / s.dt_window * (1 - 1e-12));
  if (!(windows >= 1) || windows > 1e12)
    throw UsageError((end_time_at.empty() ? "" : end_time_at + ": ") + "[coupling] end_time " +
                     number_text(end_time) + " gives " + number_text(windows) + " windows of " +
                     number_text(s.dt_window));
  s.windows = std::int64_t(windows);
  return s;
}

} // namespace hf::orch
