#include "hf/output_schema.hpp"
#include "hf/errors.hpp"
#include <filesystem>
#include <system_error>

namespace hf {

Schema output_schema() {
  Schema s;
  s.name = "output";
  s.params = {
      Param::text("folder", "run folder for every output file; relative to the working directory")
          .def("\"\""),
      Param::real("interval", "model time", "time between outputs; 0 writes 10 evenly spaced")
          .def("0.0")
          .at_least(0),
  };
  return s;
}

std::string run_folder(const CaseFile& c, const std::string& suffix) {
  std::string folder = c.section("output", output_schema()).text("folder");
  if (folder.empty()) {
    const std::filesystem::path p(c.name());
    const std::string parent = std::filesystem::absolute(p).parent_path().filename().string();
    folder =
        "runs/" + (p.stem() == "case" && !parent.empty() ? parent : p.stem().string()) + suffix;
  }
  return std::filesystem::absolute(folder).lexically_normal().string();
}

void make_run_folder(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    throw RunError(dir + ": cannot create the run folder (" + error.message() +
                   "); name another with [output] folder");
}

} // namespace hf
