// The run's figures: wall time per component, the derived quantities, and run.json.
#pragma once
#include "coupling_config.hpp"
#include "progress.hpp"
#include "subcycling.hpp"
#include <map>
#include <ostream>
#include <string>

namespace hf::orch {

// Each solver's time in the window loop is its compute, its share of the messages and its
// waiting (idle while the other solver works), which add up to the loop.
struct Timings {
  double dem_compute_s = 0, lbm_compute_s = 0;
  double messages_s = 0; // exchange wall time not spent computing: encoding, transport, decoding
  double dem_waiting_s = 0, lbm_waiting_s = 0;
  double output_s = 0, loop_s = 0, total_s = 0;
  // One window: each solver's exchange wall time (send to result) and its reported compute time.
  void add_window(double exchange_lbm, double compute_lbm, double exchange_dem, double compute_dem,
                  bool parallel);
  void print(std::ostream& out) const;
};

// The solvers' derived quantities, the sub-cycling and the ratios that tell whether a case is sane.
void print_derived(std::ostream& out, const std::map<std::string, std::string>& derived,
                   const Subcycling& sub, double dt_dem_stable, const CouplingConfig& cfg);

void write_run_json(const std::string& path, const std::string& case_name,
                    const CouplingConfig& cfg, const Subcycling& sub, double dt_dem_stable,
                    const std::map<std::string, std::string>& derived, const Timings& t,
                    const Health& h, std::int64_t windows_done, std::int64_t lbm_steps,
                    std::int64_t dem_steps, const std::string& status,
                    const std::string& placement);

} // namespace hf::orch
