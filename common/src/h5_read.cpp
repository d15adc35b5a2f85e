#include "hf/h5_read.hpp"
#include "hf/errors.hpp"
#include "hf/memory_limit.hpp"
#include <filesystem>
#include <hdf5.h>
#include <system_error>

namespace hf {

H5Array read_h5_array(const std::string& file, const std::string& dataset,
                      const std::function<void(const std::vector<std::size_t>&)>& check) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) {
    std::error_code error; // the forms that do not throw: a path past reading is "not there"
    const bool exists = std::filesystem::exists(file, error);
    throw UsageError(file + (!exists ? ": no such file"
                             : std::filesystem::is_regular_file(file, error)
                                 ? ": cannot open as HDF5 (not an HDF5 file, or no read permission)"
                                 : ": is not a file"));
  }
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  if (d < 0) {
    H5Fclose(f);
    throw UsageError(file + ": no dataset " + dataset);
  }
  const hid_t space = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Array a;
  double n = 1; // in double: the product of the dimensions may pass any integer
  for (hsize_t x : dims) a.dims.push_back(std::size_t(x)), n *= double(x);
  auto close = [&] {
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
  };
  try {
    if (check) check(a.dims); // its own message, naming what it needs
    const std::string refused = memory_shortfall(8 * n);
    if (!refused.empty()) throw UsageError(file + ": " + dataset + " needs " + refused);
  } catch (...) {
    close();
    throw;
  }
  a.values.resize(std::size_t(n));
  const herr_t status =
      n > 0 ? H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.values.data()) : 0;
  close();
  if (status < 0) throw UsageError(file + ": cannot read " + dataset + " as numbers");
  return a;
}

} // namespace hf
