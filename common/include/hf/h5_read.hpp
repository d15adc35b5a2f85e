// Reading a dataset back from an HDF5 file (case inputs: packings, solid masks).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace hf {

struct H5Array {
  std::vector<std::size_t> dims;
  std::vector<double> values; // converted to double, C order
};

// Throws UsageError naming the file and dataset if either is missing.
H5Array read_h5_array(const std::string& file, const std::string& dataset);

} // namespace hf
