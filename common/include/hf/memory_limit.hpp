// What a case asks of the machine's memory, checked before it is allocated: past the physical
// memory an allocation fails with a bare std::bad_alloc, or the system kills the run.
#pragma once
#include <string>

namespace hf {

// The machine's physical memory, in bytes.
double physical_memory_bytes();

// Empty if `bytes` fit in the physical memory, else how far they do not, "12.3 GB, more than this
// machine's 8 GB of memory", for the caller to name what needs them.
std::string memory_shortfall(double bytes);

} // namespace hf
