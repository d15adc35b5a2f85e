// Reading a dataset back from an HDF5 file (case inputs: packings, solid masks).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace hf {

struct H5Array {
  std::vector<std::size_t> dims;
  std::vector<double> values; // converted to double, C order
};

// Throws UsageError naming the file and dataset if either is missing, or if the dataset would not
// fit in the machine's memory. `check`, when given, sees the dimensions before anything is read
// and throws if they are not what the caller needs, so that a wrong dataset, however large, is
// refused without being read.
H5Array read_h5_array(const std::string& file, const std::string& dataset,
                      const std::function<void(const std::vector<std::size_t>&)>& check = {});

} // namespace hf
