// Packings on disk: /x, /y, /r in an HDF5 file, with porosity and coordination as attributes.
#pragma once
#include "hf/dem/packing.hpp"
#include <string>
#include <utility>

namespace hf::dem {

void write_particles_file(const std::string& path, const Packing& packing);
// `path` relative to the case file's folder unless absolute.
Packing read_particles_file(const std::string& path, const std::string& case_path);

// Two discs on one centre have no direction between them (their contact is undefined): the
// later of the first such pair, in the packing's order, and the earlier; {-1, -1} if none.
std::pair<long, long> shared_centre(const Packing& packing);

} // namespace hf::dem
