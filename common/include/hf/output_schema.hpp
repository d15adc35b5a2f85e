// The [output] section, shared by every executable so that a coupled case reads the same
// everywhere.
#pragma once
#include "hf/case_file.hpp"
#include "hf/schema.hpp"
#include <string>

namespace hf {

Schema output_schema();

// The run folder, absolute: [output] folder, or runs/NAME where NAME is the case's folder (for a
// file called case.toml) or file name, followed by `suffix` ("_lbm" for a standalone LBM run).
// Only named, not created: a --check writes nothing.
std::string run_folder(const CaseFile& c, const std::string& suffix = "");

// Creates the run folder `dir` and the folders above it where they are missing; RunError, naming
// it and [output] folder, where it cannot (a file in its place, no permission).
void make_run_folder(const std::string& dir);

} // namespace hf
