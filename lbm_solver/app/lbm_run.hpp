// Running an LBM case: standalone (walls, inlets, outlets, discs fixed or moving on their own) or
// as the coupled "lbm" participant whose discs are the DEM's particles.
#pragma once
#include "hf/case_file.hpp"
#include "hf/cp/participant.hpp"
#include "lbm_case.hpp"
#include "lbm_output.hpp"
#include <memory>

namespace hf::lbm {

// Prints the unit conversion and what it derives, for --check and the start of a run.
void print_derived(const LbmCase& lc, std::ostream& out);

int run_standalone(const CaseFile& c, bool check_only);

// The precision-independent face of the coupled participant.
std::unique_ptr<cp::Participant> make_participant();

} // namespace hf::lbm
