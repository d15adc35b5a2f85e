// What a case asks of the machine's memory, checked before it is allocated: past the physical
// memory an allocation fails with a bare std::bad_alloc, or the system kills the run.
#pragma once
#include <string>

namespace hf {

// The machine's physical memory, in bytes.
double physical_memory_bytes();

// Empty if `bytes` fit in the physical memory, else the reason, "needs 12.3 GB, more than this
// machine's 8.0 GB of memory", for the caller to name the key or file it comes from.
std::string memory_shortfall(double bytes);

} // namespace hf
