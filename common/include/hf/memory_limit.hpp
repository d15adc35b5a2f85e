// What a case asks of the machine's memory, checked before it is allocated, so that it is refused
// naming the key: past the physical memory an allocation fails (run_main's "out of memory", which
// cannot say what asked), or the system kills the run.
#pragma once
#include <string>

namespace hf {

// The machine's physical memory, in bytes.
double physical_memory_bytes();

// Empty if `bytes` fit in the physical memory, else how far they do not, "12.3 GB, more than this
// machine's 8 GB of memory", for the caller to name what needs them.
std::string memory_shortfall(double bytes);

} // namespace hf
