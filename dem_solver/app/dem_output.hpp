// DEM output in the run folder: dem.h5 (a group per output: particles, intact bonds; the fracture
// event table and the energy series rewritten whole), dem.xmf for ParaView, and dem_series.csv.
#pragma once
#include "dem_case.hpp"
#include "hf/dem/simulation.hpp"
#include "hf/series_csv.hpp"
#include <memory>
#include <string>
#include <vector>

namespace hf::dem {

class DemOutput {
public:
  // Creates the run folder's dem.h5 with the case text as an attribute.
  DemOutput(const std::string& run_dir, const std::string& case_text);
  ~DemOutput();
  // Writes output number `index` at time t; returns its XDMF grid (paths relative to the run
  // folder).
  std::string write(const System& sys, std::int64_t index, double t,
                    const std::vector<double>& fluid_fx, const std::vector<double>& fluid_fy);
  // One row of the time series: energies, broken bonds, walls.
  void series(System& sys, const std::vector<Grip>& grips);
  void close();

private:
  std::string dir_, h5_;
  std::vector<std::string> steps_;
  std::unique_ptr<SeriesCsv> series_;
  std::int64_t last_series_step_ = -1;
};

} // namespace hf::dem
