#include "particles_file.hpp"
#include "hf/errors.hpp"
#include "hf/h5_file.hpp"
#include "hf/h5_read.hpp"
#include <filesystem>

namespace hf::dem {

void write_particles_file(const std::string& path, const Packing& pk) {
  H5File f = H5File::create(path);
  f.write("/x", {pk.x.size()}, pk.x.data());
  f.write("/y", {pk.y.size()}, pk.y.data());
  f.write("/r", {pk.r.size()}, pk.r.data());
  f.attribute("/", "porosity", pk.porosity);
  f.attribute("/", "coordination", pk.coordination);
  f.attribute("/", "count", std::int64_t(pk.x.size()));
  f.close();
}

Packing read_particles_file(const std::string& path, const std::string& case_path) {
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(case_path).parent_path() / p;
  Packing pk;
  pk.x = read_h5_array(p.string(), "/x").values;
  pk.y = read_h5_array(p.string(), "/y").values;
  pk.r = read_h5_array(p.string(), "/r").values;
  if (pk.y.size() != pk.x.size() || pk.r.size() != pk.x.size())
    throw UsageError(p.string() + ": /x, /y and /r differ in length");
  return pk;
}

} // namespace hf::dem
