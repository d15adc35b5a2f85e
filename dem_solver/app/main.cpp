// dem_solver CASE.toml [--set key=value] [--check] | --connect ENDPOINT | pack ...
#include "dem_case.hpp"
#include "dem_run.hpp"
#include "hf/command_line.hpp"
#include "hf/errors.hpp"
#include "hf/output_schema.hpp"
#include "pack_command.hpp"

int main(int argc, char** argv) {
  return hf::run_main("dem_solver", [&] {
    const hf::CommandLineSpec spec{
        "dem_solver",
        "CASE.toml [--set SECTION.KEY=VALUE] [--check] | --connect ENDPOINT | pack --width W ...",
        "Bonded-disc discrete element solver: discs with linear spring-dashpot contacts and "
        "Coulomb\n"
        "friction, brittle 2-D beam bonds that break in tension or shear, fixed, moving and servo "
        "walls.\n"
        "Standalone it runs the [dem] section of a case; with --connect it is the coupled 'dem'\n"
        "participant; 'pack' writes a dense random packing (--width --height --r-min --r-max\n"
        "[--size-exponent] [--hole X,Y,R] [--seed] --out FILE.h5).",
        true,
        false,
        {"pack"},
        [] {
          std::vector<hf::Schema> s = hf::dem::dem_schemas();
          s.push_back(hf::output_schema());
          return hf::keys_markdown(s);
        }};
    const hf::CommandLine cl = hf::parse_command_line(argc, argv, spec);
    if (cl.subcommand == "pack") {
      if (!cl.positional.empty() || cl.check || !cl.overrides.empty() || !cl.connect.empty())
        throw hf::UsageError("pack takes only its own options (--width ... --out FILE.h5), not " +
                             (cl.positional.empty() ? std::string("--check, --set or --connect")
                                                    : "'" + cl.positional[0] + "'"));
      return hf::dem::run_pack(cl.options);
    }
    if (!cl.connect.empty()) {
      hf::dem::DemParticipant participant;
      return hf::cp::run_participant(participant, {"dem", "dem_solver", hf::version_text(), ""},
                                     cl.connect);
    }
    const hf::CaseFile c = hf::CaseFile::load(cl.positional[0], cl.overrides);
    c.allow_sections({"dem", "lbm", "coupling", "output"});
    return hf::dem::run_standalone(c, cl.check);
  });
}
