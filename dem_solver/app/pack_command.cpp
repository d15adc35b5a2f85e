#include "pack_command.hpp"
#include "hf/errors.hpp"
#include "particles_file.hpp"
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

namespace hf::dem {
namespace {

double number(const std::map<std::string, std::string>& o, const std::string& key, double fallback,
              bool required) {
  auto it = o.find(key);
  if (it == o.end()) {
    if (required) throw UsageError("pack: --" + key + " is required");
    return fallback;
  }
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size() || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw UsageError("pack: --" + key + " " + it->second + " is not a finite number");
  }
}

// --seed: a whole number from 0 to 2^64 - 1 (a cast from a double would make -1, nan and 1e30 one
// seed).
std::uint64_t seed(const std::map<std::string, std::string>& o) {
  const auto it = o.find("seed");
  if (it == o.end()) return 1;
  const std::string& t = it->second;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(t.c_str(), &end, 10);
  if (t.empty() || t[0] == '-' || *end != '\0' || errno == ERANGE)
    throw UsageError("pack: --seed " + t + " is not a whole number from 0 to 2^64 - 1");
  return v;
}

} // namespace

int run_pack(const std::vector<std::string>& options) {
  std::map<std::string, std::string> o;
  for (const auto& kv : options) {
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    static const char* known[] = {"width",         "height", "r-min", "r-max",
                                  "size-exponent", "hole",   "seed",  "out"};
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) throw UsageError("pack: unknown option --" + key);
    if (o.count(key)) throw UsageError("pack: --" + key + " given twice");
    o[key] = kv.substr(eq + 1);
  }
  PackingParams pp;
  pp.width = number(o, "width", 0, true);
  pp.height = number(o, "height", 0, true);
  pp.r_min = number(o, "r-min", 0, true);
  pp.r_max = number(o, "r-max", 0, true);
  pp.size_exponent = number(o, "size-exponent", 0, false);
  pp.seed = seed(o);
  if (o.count("hole")) {
    std::istringstream in(o["hole"]);
    char c1 = 0, c2 = 0;
    if (!(in >> pp.hole_x >> c1 >> pp.hole_y >> c2 >> pp.hole_radius) || c1 != ',' || c2 != ',' ||
        !(in >> std::ws).eof() || !std::isfinite(pp.hole_x) || !std::isfinite(pp.hole_y) ||
        !std::isfinite(pp.hole_radius))
      throw UsageError("pack: --hole takes X,Y,R, three finite numbers, got " + o["hole"]);
  }
  if (!o.count("out")) throw UsageError("pack: --out FILE.h5 is required");
  pp.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const Packing pk = generate_packing(pp);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (pk.x.empty())
    throw UsageError("pack: no disc fits in the rectangle outside the hole; nothing written to " +
                     o["out"]);
  write_particles_file(o["out"], pk);
  std::printf("pack: %zu discs, porosity %.4f, mean coordination %.3f, %.2f s -> %s\n", pk.x.size(),
              pk.porosity, pk.coordination, s, o["out"].c_str());
  return 0;
}

} // namespace hf::dem
