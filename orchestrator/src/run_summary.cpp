#include "run_summary.hpp"
#include "hf/errors.hpp"
#include "hf/replace_file.hpp"
#include "hf/utf8.hpp"
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <sstream>

namespace hf::orch {

void Timings::add_window(double ex_l, double c_l, double ex_d, double c_d, bool parallel) {
  lbm_compute_s += c_l;
  dem_compute_s += c_d;
  messages_s += std::max(0.0, ex_l - c_l) + std::max(0.0, ex_d - c_d);
  if (parallel) {
    // Both start together: the faster one waits for the slower.
    (ex_l > ex_d ? dem_waiting_s : lbm_waiting_s) += std::abs(ex_l - ex_d);
  } else {
    // Staggered: each waits while the other works.
    lbm_waiting_s += ex_d;
    dem_waiting_s += ex_l;
  }
}

void Timings::print(std::ostream& out) const {
  char line[128];
  out << "component          wall s   share of the window loop\n";
  auto row = [&](const char* name, double s) {
    std::snprintf(line, sizeof line, "%-16s %9.3f   %5.1f %%\n", name, s,
                  loop_s > 0 ? 100 * s / loop_s : 0.0);
    out << line;
  };
  row("DEM compute", dem_compute_s);
  row("LBM compute", lbm_compute_s);
  row("messages", messages_s);
  row("DEM waiting", dem_waiting_s);
  row("LBM waiting", lbm_waiting_s);
  row("output", output_s);
  row("window loop", loop_s);
  std::snprintf(line, sizeof line, "%-16s %9.3f\n", "total", total_s);
  out << line << "(each solver's compute, messages and waiting add up to the loop)\n";
}

namespace {

double number_or_nan(const std::map<std::string, std::string>& m, const std::string& key) {
  auto it = m.find(key);
  if (it == m.end()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return *end == '\0' ? v : NAN;
}

std::string json_string(const std::string& s) {
  std::ostringstream o;
  o << '"';
  for (char c : valid_utf8(s)) { // JSON text is UTF-8
    if (c == '"' || c == '\\')
      o << '\\' << c;
    else if (c == '\n')
      o << "\\n";
    else if (static_cast<unsigned char>(c) < 0x20)
      o << "\\u" << std::hex << std::setw(4) << std::setfill('0') << int(c) << std::dec;
    else
      o << c;
  }
  o << '"';
  return o.str();
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

} // namespace

void print_derived(std::ostream& out, const std::map<std::string, std::string>& derived,
                   const Subcycling& sub, double dt_dem_stable, const CouplingConfig& cfg) {
  out << "derived quantities:\n";
  for (const auto& [k, v] : derived)
    out << "  " << std::left << std::setw(34) << k << " " << v << "\n";
  char line[200];
  std::snprintf(line, sizeof line,
                "sub-cycling: window %.6g = %lld LBM steps of %.6g = %lld DEM steps of %.6g "
                "(stable DEM step %.6g, ratio %.3f); %lld windows to t = %.6g, %s scheme\n",
                sub.dt_window, static_cast<long long>(sub.lbm_steps), sub.dt_lbm,
                static_cast<long long>(sub.dem_steps), sub.dt_dem, dt_dem_stable,
                sub.dt_dem / dt_dem_stable, static_cast<long long>(sub.windows), cfg.end_time,
                cfg.scheme == Scheme::Serial ? "serial" : "parallel");
  out << line;
  // The pressure that breaks the rock must stay inside the lattice's weakly compressible range. The
  // DEM estimates it by its bonds' tensile strength, Hubbert and Willis's P_b = T with no far-field
  // stress; the assembly's own strength differs (borehole_small breaks at 1.13e-3 for 1e-3).
  const double p_break = number_or_nan(derived, "dem.breakdown_pressure");
  const double p_limit = number_or_nan(derived, "lbm.pressure_limit");
  if (std::isfinite(p_break) && std::isfinite(p_limit)) {
    std::snprintf(line, sizeof line,
                  "breakdown pressure about %.4g (the bonds' tensile strength) against the "
                  "lattice's weakly compressible limit %.4g "
                  "(10 %% density change): ratio %.3f%s\n",
                  p_break, p_limit, p_break / p_limit,
                  p_break > p_limit ? "  WARNING: above the limit" : "");
    out << line;
  }
}

void write_run_json(const std::string& path, const std::string& case_name,
                    const CouplingConfig& cfg, const Subcycling& sub, double dt_dem_stable,
                    const std::map<std::string, std::string>& derived, const Timings& t,
                    const Health& h, std::int64_t windows_done, std::int64_t lbm_steps,
                    std::int64_t dem_steps, const std::string& status,
                    const std::string& placement) {
  std::ostringstream o;
  o << "{\n  \"case\": " << json_string(case_name) << ",\n  \"status\": " << json_string(status)
    << ",\n  \"scheme\": " << json_string(cfg.scheme == Scheme::Serial ? "serial" : "parallel")
    << ",\n  \"placement\": " << json_string(placement) << ",\n  \"windows\": " << sub.windows
    << ",\n  \"windows_done\": " << windows_done << ",\n  \"lbm_steps\": " << lbm_steps
    << ",\n  \"dem_steps\": " << dem_steps
    << ",\n  \"subcycling\": {\"dt_window\": " << json_number(sub.dt_window)
    << ", \"lbm_steps_per_window\": " << sub.lbm_steps
    << ", \"dt_lbm\": " << json_number(sub.dt_lbm)
    << ", \"dem_steps_per_window\": " << sub.dem_steps
    << ", \"dt_dem\": " << json_number(sub.dt_dem)
    << ", \"dt_dem_stable\": " << json_number(dt_dem_stable) << "},\n  \"timings_s\": {"
    << "\"dem_compute\": " << json_number(t.dem_compute_s)
    << ", \"lbm_compute\": " << json_number(t.lbm_compute_s)
    << ", \"messages\": " << json_number(t.messages_s)
    << ", \"dem_waiting\": " << json_number(t.dem_waiting_s)
    << ", \"lbm_waiting\": " << json_number(t.lbm_waiting_s)
    << ", \"output\": " << json_number(t.output_s) << ", \"window_loop\": " << json_number(t.loop_s)
    << ", \"total\": " << json_number(t.total_s)
    << "},\n  \"last\": {\"broken_bonds\": " << h.broken_bonds
    << ", \"borehole_pressure\": " << json_number(h.borehole_pressure)
    << ", \"max_mach\": " << json_number(h.max_mach)
    << ", \"injected_mass\": " << json_number(h.injected_mass) << "},\n  \"derived\": {";
  bool first = true;
  for (const auto& [k, v] : derived) {
    o << (first ? "\n    " : ",\n    ") << json_string(k) << ": " << json_string(v);
    first = false;
  }
  o << "\n  }\n}\n";
  replace_file(path, o.str(), "run summary");
}

} // namespace hf::orch
