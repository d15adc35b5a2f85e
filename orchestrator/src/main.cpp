// orchestrator CASE.toml [--set key=value] [--check] [--attach]: launches dem_solver and
// lbm_solver (or waits for solvers started elsewhere) and drives the coupled run.
#include "coupled_run.hpp"
#include "coupling_config.hpp"
#include "hf/command_line.hpp"
#include "hf/output_schema.hpp"
#include <filesystem>

int main(int argc, char** argv) {
  return hf::run_main("orchestrator", [&] {
    const hf::CommandLineSpec spec{
        "orchestrator",
        "CASE.toml [--set SECTION.KEY=VALUE] [--check] [--attach]",
        "Runs a coupled DEM-LBM case: launches the dem and lbm participants (the commands in\n"
        "[coupling]), checks their protocol versions, splits each coupling window into whole "
        "numbers\n"
        "of DEM and LBM steps, drives the windows, schedules the output of both, and writes "
        "run.json\n"
        "and run.xmf (particles and fluid together) in the run folder.",
        false,
        true,
        {},
        [] {
          return hf::keys_markdown({hf::orch::coupling_schema(), hf::output_schema()});
        }};
    const hf::CommandLine cl = hf::parse_command_line(argc, argv, spec);
    const hf::CaseFile c = hf::CaseFile::load(cl.positional[0], cl.overrides);
    c.allow_sections({"dem", "lbm", "coupling", "output"});
    const std::string program_dir =
        std::filesystem::canonical("/proc/self/exe").parent_path().string();
    const hf::orch::CouplingConfig cfg = hf::orch::read_coupling(c, program_dir);
    return hf::orch::run_coupled(c, cfg, {cl.check, cl.attach});
  });
}
