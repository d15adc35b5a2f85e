// What the solvers report each window, and the progress line printed every few seconds.
#pragma once
#include "hf/cp/message.hpp"
#include "hf/series_csv.hpp"
#include <chrono>
#include <cstdint>
#include <string>

namespace hf::orch {

struct Health {
  double max_mach = 0, borehole_pressure = 0, injected_mass = 0;
  std::int64_t broken_bonds = 0;
  double kinetic_energy = 0;
  double lbm_compute_s = 0, dem_compute_s = 0; // of the last window
  // The work and the exchange of the last window: fluid nodes the LBM updated (-1 if it does not
  // say), the particles whose state came from the DEM and went to the LBM, and whose forces came
  // back from the LBM; and the array bytes of the STEP to the LBM and of its RESULT.
  std::int64_t active_nodes = -1, particles_from_dem = 0, particles_to_lbm = 0,
               particles_from_lbm = 0;
  std::int64_t bytes_to_lbm = 0, bytes_from_lbm = 0;
  void update_lbm(const cp::Message& result);
  void update_dem(const cp::Message& result);
};

// series.csv in the run folder: one row per window of what the solvers reported, each on disk
// as soon as it is added.
class SeriesFile {
public:
  explicit SeriesFile(const std::string& path);
  void add(std::int64_t window, double t, const Health& h);

private:
  SeriesCsv file_;
};

class Progress {
public:
  Progress(double interval_s, std::int64_t windows);
  // Prints a line if the interval has passed since the last one, or if `force`.
  void report(std::int64_t windows_done, double t, const Health& h, bool force);

private:
  using Clock = std::chrono::steady_clock;
  double interval_s_;
  std::int64_t windows_;
  Clock::time_point start_, last_;
};

} // namespace hf::orch
