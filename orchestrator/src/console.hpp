// The orchestrator's terminal, shared by its own lines and its solvers' forwarded ones: each write
// is whole, so lines of the three processes never interleave mid-line.
#pragma once
#include <ostream>
#include <string>

namespace hf::orch {

// Writes `text` (one or more whole lines) to `out` and flushes, holding the console lock.
void print_lines(std::ostream& out, const std::string& text);

} // namespace hf::orch
