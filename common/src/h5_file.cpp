#include "hf/h5_file.hpp"
#include "hf/errors.hpp"
#include <hdf5.h>

namespace hf {
namespace {

void check(herr_t status, const std::string& what, const std::string& file) {
  if (status < 0) throw RunError(file + ": HDF5 failed to " + what);
}

// Opens or creates every group along `path`; the caller closes the returned id.
hid_t open_groups(hid_t file, const std::string& path, const std::string& file_name) {
  hid_t current = H5Gopen2(file, "/", H5P_DEFAULT);
  std::size_t pos = 1;
  while (pos < path.size()) {
    std::size_t end = path.find('/', pos);
    if (end == std::string::npos) end = path.size();
    const std::string name = path.substr(pos, end - pos);
    pos = end + 1;
    if (name.empty()) continue;
    hid_t next = H5Lexists(current, name.c_str(), H5P_DEFAULT) > 0
                     ? H5Gopen2(current, name.c_str(), H5P_DEFAULT)
                     : H5Gcreate2(current, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(current);
    if (next < 0) throw RunError(file_name + ": HDF5 cannot open or create group " + path);
    current = next;
  }
  return current;
}

} // namespace

H5File H5File::create(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // The 1.8 file format stores large attributes densely: a case text over 64 KB fits.
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (id < 0) throw RunError(path + ": cannot create the HDF5 file");
  return H5File(id, path);
}

H5File H5File::append(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (id < 0) throw RunError(path + ": cannot open the HDF5 file for writing");
  return H5File(id, path);
}

H5File::H5File(H5File&& o) noexcept : id_(o.id_), path_(std::move(o.path_)) {
  o.id_ = -1;
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(id_);
}

void H5File::close() {
  if (id_ < 0) return;
  H5Fflush(id_, H5F_SCOPE_GLOBAL);
  check(H5Fclose(id_), "close the file", path_);
  id_ = -1;
}

std::int64_t H5File::group(const std::string& path) {
  return open_groups(id_, path, path_);
}

void H5File::write_raw(const std::string& path, const std::vector<std::size_t>& dims,
                       std::int64_t type, const void* data) {
  const auto slash = path.rfind('/');
  const hid_t parent = open_groups(id_, path.substr(0, slash), path_);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  const hid_t space = H5Screate_simple(int(d.size()), d.data(), nullptr);
  const std::string name = path.substr(slash + 1);
  if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0)
    H5Ldelete(parent, name.c_str(), H5P_DEFAULT);
  const hid_t set =
      H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  herr_t status = set < 0 ? -1 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  H5Gclose(parent);
  check(status, "write dataset " + path, path_);
}

void H5File::write(const std::string& p, const std::vector<std::size_t>& d, const double* x) {
  write_raw(p, d, H5T_NATIVE_DOUBLE, x);
}
void H5File::write(const std::string& p, const std::vector<std::size_t>& d, const float* x) {
  write_raw(p, d, H5T_NATIVE_FLOAT, x);
}
void H5File::write(const std::string& p, const std::vector<std::size_t>& d, const std::int64_t* x) {
  write_raw(p, d, H5T_NATIVE_INT64, x);
}
void H5File::write(const std::string& p, const std::vector<std::size_t>& d, const std::uint8_t* x) {
  write_raw(p, d, H5T_NATIVE_UINT8, x);
}

namespace {
void write_attribute(hid_t g, const std::string& name, hid_t type, const void* value,
                     const std::string& file) {
  if (H5Aexists(g, name.c_str()) > 0) H5Adelete(g, name.c_str());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(g, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t status = a < 0 ? -1 : H5Awrite(a, type, value);
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  check(status, "write attribute " + name, file);
}
} // namespace

void H5File::attribute(const std::string& group, const std::string& name, double value) {
  const hid_t g = this->group(group);
  write_attribute(g, name, H5T_NATIVE_DOUBLE, &value, path_);
  H5Gclose(g);
}

void H5File::attribute(const std::string& group, const std::string& name, std::int64_t value) {
  const hid_t g = this->group(group);
  write_attribute(g, name, H5T_NATIVE_INT64, &value, path_);
  H5Gclose(g);
}

void H5File::attribute(const std::string& group, const std::string& name,
                       const std::string& value) {
  const hid_t g = this->group(group);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  H5Tset_cset(type, H5T_CSET_UTF8);
  write_attribute(g, name, type, value.empty() ? "" : value.data(), path_);
  H5Tclose(type);
  H5Gclose(g);
}

} // namespace hf
