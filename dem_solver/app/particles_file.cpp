#include "particles_file.hpp"
#include "hf/errors.hpp"
#include "hf/h5_file.hpp"
#include "hf/h5_read.hpp"
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <sstream>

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
  // What no rock can hold, refused here with its row: such values failed later as an unstable
  // run or a vector too large, naming neither the file nor the disc.
  auto row = [&](std::size_t i) {
    std::ostringstream m;
    m.precision(17);
    m << p.string() << ": disc " << i << " (x = " << pk.x[i] << ", y = " << pk.y[i]
      << ", r = " << pk.r[i] << ")";
    return m.str();
  };
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (std::size_t i = 0; i < pk.x.size(); ++i) {
    if (!std::isfinite(pk.x[i]) || !std::isfinite(pk.y[i]))
      throw UsageError(row(i) + ": the centre is not finite");
    if (!(pk.r[i] > 0.0 && std::isfinite(pk.r[i])))
      throw UsageError(row(i) + ": the radius must be positive and finite");
    lo[0] = std::min(lo[0], pk.x[i]), hi[0] = std::max(hi[0], pk.x[i]);
    lo[1] = std::min(lo[1], pk.y[i]), hi[1] = std::max(hi[1], pk.y[i]);
  }
  if (!std::isfinite(hi[0] - lo[0]) || !std::isfinite(hi[1] - lo[1]))
    throw UsageError(p.string() + ": the discs spread over more than a double can span");
  const auto [later, earlier] = shared_centre(pk);
  if (later >= 0)
    throw UsageError(row(std::size_t(later)) + ": the same centre as disc " +
                     std::to_string(earlier));
  return pk;
}

std::pair<long, long> shared_centre(const Packing& pk) {
  std::vector<std::size_t> order(pk.x.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (pk.x[a] != pk.x[b]) return pk.x[a] < pk.x[b];
    return pk.y[a] != pk.y[b] ? pk.y[a] < pk.y[b] : a < b; // the later disc is named
  });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (pk.x[order[k]] == pk.x[order[k - 1]] && pk.y[order[k]] == pk.y[order[k - 1]])
      return {long(order[k]), long(order[k - 1])};
  return {-1, -1};
}

} // namespace hf::dem
