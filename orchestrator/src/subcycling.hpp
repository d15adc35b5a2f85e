// Splitting a coupling window into whole numbers of LBM and DEM steps:
// dt_c = n_lbm dt_lbm = n_dem dt_dem exactly, with n_dem = ceil(dt_c / dt_dem_stable) so the
// imposed DEM step never exceeds the stable one.
#pragma once
#include <cstdint>
#include <string>

namespace hf::orch {

struct Subcycling {
  double dt_window = 0;
  std::int64_t lbm_steps = 0, dem_steps = 0;
  double dt_lbm = 0, dt_dem = 0;
  std::int64_t windows = 0;
};

// Throws UsageError for non-positive steps or a window count that would overflow (naming
// end_time_at, where the case sets end_time, if given).
Subcycling subcycle(double dt_lbm, std::int64_t lbm_steps_per_window, double dt_dem_stable,
                    double end_time, const std::string& end_time_at = "");

} // namespace hf::orch
