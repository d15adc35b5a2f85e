// lbm_solver CASE.toml [--set key=value] [--check] | --connect ENDPOINT
#include "hf/command_line.hpp"
#include "hf/output_schema.hpp"
#include "lbm_case.hpp"
#include "lbm_run.hpp"

int main(int argc, char** argv) {
  return hf::run_main("lbm_solver", [&] {
    const hf::CommandLineSpec spec{
        "lbm_solver",
        "CASE.toml [--set SECTION.KEY=VALUE] [--check] | --connect ENDPOINT",
        "D2Q9 lattice Boltzmann solver (BGK or TRT, Guo forcing, float or double) with walls, "
        "inlets,\n"
        "outlets, discs as moving curved walls (Yu et al. 2003) and injection (the seed's Eq. 7).\n"
        "Standalone it runs the [lbm] section of a case; with --connect it is the coupled 'lbm'\n"
        "participant whose discs are the DEM's particles.",
        true,
        false,
        {},
        [] {
          std::vector<hf::Schema> s = hf::lbm::lbm_schemas();
          s.push_back(hf::output_schema());
          return hf::keys_markdown(s);
        }};
    const hf::CommandLine cl = hf::parse_command_line(argc, argv, spec);
    if (!cl.connect.empty()) {
      auto participant = hf::lbm::make_participant();
      return hf::cp::run_participant(*participant, {"lbm", "lbm_solver", hf::version_text(), ""},
                                     cl.connect);
    }
    const hf::CaseFile c = hf::CaseFile::load(cl.positional[0], cl.overrides);
    c.allow_sections({"dem", "lbm", "coupling", "output"});
    return hf::lbm::run_standalone(c, cl.check);
  });
}
