#include "progress.hpp"
#include "console.hpp"
#include "hf/errors.hpp"
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

namespace hf::orch {
namespace {

// An optional number in the metadata: absent or malformed keeps `fallback`.
double optional_number(const cp::Message& m, const char* key, double fallback) {
  const auto it = m.meta.find(key);
  if (it == m.meta.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return end && *end == '\0' ? v : fallback;
}

std::string duration_text(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, int(s) % 3600 / 60);
  return buf;
}

} // namespace

void Health::update_lbm(const cp::Message& r) {
  max_mach = optional_number(r, "max_mach", max_mach);
  borehole_pressure = optional_number(r, "borehole_pressure", borehole_pressure);
  injected_mass = optional_number(r, "injected_mass", injected_mass);
  lbm_compute_s = optional_number(r, "compute_s", 0);
  active_nodes = std::int64_t(optional_number(r, "active_nodes", -1));
}

void Health::update_dem(const cp::Message& r) {
  broken_bonds = std::int64_t(optional_number(r, "broken_bonds", double(broken_bonds)));
  kinetic_energy = optional_number(r, "kinetic_energy", kinetic_energy);
  dem_compute_s = optional_number(r, "compute_s", 0);
}

SeriesFile::SeriesFile(const std::string& path) : file_(path) {
  file_.add("window,time,broken_bonds,borehole_pressure,injected_mass,max_mach,kinetic_energy,"
            "lbm_active_nodes,particles_from_dem,particles_to_lbm,particles_from_lbm,"
            "bytes_to_lbm,bytes_from_lbm");
  file_.end_row();
}

void SeriesFile::add(std::int64_t window, double t, const Health& h) {
  file_.add("%lld,%.10g,%lld,%.10g,%.10g,%.6g,%.10g,%lld,%lld,%lld,%lld,%lld,%lld",
            static_cast<long long>(window), t, static_cast<long long>(h.broken_bonds),
            h.borehole_pressure, h.injected_mass, h.max_mach, h.kinetic_energy,
            static_cast<long long>(h.active_nodes), static_cast<long long>(h.particles_from_dem),
            static_cast<long long>(h.particles_to_lbm),
            static_cast<long long>(h.particles_from_lbm), static_cast<long long>(h.bytes_to_lbm),
            static_cast<long long>(h.bytes_from_lbm));
  file_.end_row();
}

Progress::Progress(double interval_s, std::int64_t windows)
    : interval_s_(interval_s), windows_(windows), start_(Clock::now()), last_(start_) {}

void Progress::report(std::int64_t done, double t, const Health& h, bool force) {
  const auto now = Clock::now();
  if (!force && std::chrono::duration<double>(now - last_).count() < interval_s_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  const double left = rate > 0 ? (windows_ - done) / rate : 0;
  char line[200];
  std::snprintf(
      line, sizeof line,
      "window %lld/%lld  t=%.4g  broken=%lld  p_bore=%.4g  Ma_max=%.3f  %.1f win/s  left %s",
      static_cast<long long>(done), static_cast<long long>(windows_), t,
      static_cast<long long>(h.broken_bonds), h.borehole_pressure, h.max_mach, rate,
      duration_text(left).c_str());
  print_lines(std::cout, line);
}

} // namespace hf::orch
