// Packings on disk: /x, /y, /r in an HDF5 file, with porosity and coordination as attributes.
#pragma once
#include "hf/dem/packing.hpp"
#include <string>

namespace hf::dem {

void write_particles_file(const std::string& path, const Packing& packing);
// `path` relative to the case file's folder unless absolute.
Packing read_particles_file(const std::string& path, const std::string& case_path);

} // namespace hf::dem
