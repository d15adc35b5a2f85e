// The orchestrator's part of a case: [coupling] and [output].
#pragma once
#include "hf/case_file.hpp"
#include <string>
#include <vector>

namespace hf::orch {

enum class Scheme { Serial, Parallel };

struct CouplingConfig {
  Scheme scheme = Scheme::Serial;
  double end_time = 0;
  std::string end_time_at; // where the case sets it: file and line, or the --set
  std::int64_t lbm_steps_per_window = 1;
  double move_tolerance = 0.01; // in lattice spacings, see kinematics_filter.hpp
  bool pin = true;              // share one core for the messages (placement.hpp)
  double step_deadline_s = 60, connect_deadline_s = 30, progress_interval_s = 2;
  std::string endpoint;
  std::vector<std::string> dem_command, lbm_command;
  std::string run_dir;
  std::string case_path; // the case file's absolute path, as CONFIG sends it
  double output_interval = 0;
};

Schema coupling_schema();
// Reads [coupling] and [output]; `program_dir` locates dem_solver and lbm_solver by default.
CouplingConfig read_coupling(const CaseFile& c, const std::string& program_dir);

} // namespace hf::orch
