#include "coupling_config.hpp"
#include "hf/endpoint_syntax.hpp"
#include "hf/errors.hpp"
#include "hf/output_schema.hpp"
#include "hf/utf8.hpp"
#include <filesystem>
#include <sstream>

namespace hf::orch {

Schema coupling_schema() {
  Schema s;
  s.name = "coupling";
  s.params = {
      Param::text("scheme", "serial (staggered) or parallel (concurrent, forces lagged one window)",
                  {"serial", "parallel"})
          .def("\"serial\""),
      Param::real("end_time", "model time",
                  "simulated time to reach; the run ends with the first window that reaches it")
          .above(0),
      Param::integer("lbm_steps_per_window",
                     "LBM steps in one coupling window; the coupling is explicit, so a long "
                     "window can go unstable (borehole_small: serial up to 8, parallel 2; "
                     "bench/studies/README.md, study 5)")
          .def("1")
          .at_least(1),
      Param::real("step_deadline", "s",
                  "longest wait for a solver's answer before it counts as hung")
          .def("60.0")
          .at_least(0.001) // kept in whole milliseconds: below one it counted as none
          .at_most(1e6),
      Param::real("connect_deadline", "s", "longest wait for both solvers to say HELLO")
          .def("30.0")
          .at_least(0.001)
          .at_most(1e6),
      Param::real("progress_interval", "s", "wall time between progress lines").def("2.0").above(0),
      Param::real("move_tolerance", "lattice spacings",
                  "a particle that felt no fluid in the last window goes to the LBM only once it "
                  "has moved this far since it last went; 0 sends every particle every window")
          .def("0.01")
          .at_least(0),
      Param::boolean("pin",
                     "in the serial scheme, the orchestrator, the DEM and the LBM's first thread "
                     "share one core and the LBM's other threads take the rest, so that messages "
                     "need not wake another core; false leaves the processes to the system")
          .def("true"),
      Param::text("endpoint",
                  "where the orchestrator binds: empty for an ipc:// socket in /tmp, or "
                  "tcp://HOST:PORT (needed with --attach)")
          .def("\"\""),
      Param::text("dem_command",
                  "command that starts the DEM participant (empty: dem_solver beside "
                  "the orchestrator); --connect ENDPOINT is appended")
          .def("\"\""),
      Param::text("lbm_command", "the same for the LBM participant").def("\"\""),
  };
  return s;
}

namespace {
std::vector<std::string> split_words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}
} // namespace

CouplingConfig read_coupling(const CaseFile& c, const std::string& program_dir) {
  const Section s = c.section("coupling", coupling_schema());
  const Section o = c.section("output", output_schema());
  CouplingConfig cfg;
  cfg.scheme = s.text("scheme") == "parallel" ? Scheme::Parallel : Scheme::Serial;
  cfg.end_time = s.real("end_time");
  cfg.end_time_at = s.where("end_time");
  cfg.lbm_steps_per_window = s.integer("lbm_steps_per_window");
  cfg.step_deadline_s = s.real("step_deadline");
  cfg.connect_deadline_s = s.real("connect_deadline");
  cfg.progress_interval_s = s.real("progress_interval");
  cfg.move_tolerance = s.real("move_tolerance");
  cfg.pin = s.flag("pin");
  cfg.endpoint = s.text("endpoint");
  const std::string fault = cfg.endpoint.empty() ? "" : endpoint_fault(cfg.endpoint, true);
  if (!fault.empty()) s.fail("endpoint", "= \"" + cfg.endpoint + "\" " + fault);
  cfg.dem_command = split_words(s.text("dem_command"));
  cfg.lbm_command = split_words(s.text("lbm_command"));
  if (cfg.dem_command.empty()) cfg.dem_command = {program_dir + "/dem_solver"};
  if (cfg.lbm_command.empty()) cfg.lbm_command = {program_dir + "/lbm_solver"};
  cfg.run_dir = run_folder(c);
  // CONFIG carries both paths to the solvers as metadata, which is UTF-8 (PROTOCOL.md section 5):
  // as they go, absolute (a relative case name in a folder whose name is not UTF-8 passed).
  cfg.case_path = std::filesystem::absolute(c.name()).lexically_normal().string();
  for (const std::string& path : {cfg.case_path, cfg.run_dir})
    if (invalid_utf8_at(path) != std::string::npos)
      throw UsageError(valid_utf8(path) +
                       ": the solvers are sent this path, and the protocol takes UTF-8 text "
                       "only; rename it (each byte that is not UTF-8 shows as U+FFFD)");
  cfg.output_interval = o.real("interval");
  return cfg;
}

} // namespace hf::orch
