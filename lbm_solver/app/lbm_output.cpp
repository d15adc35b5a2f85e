#include "lbm_output.hpp"
#include "hf/command_line.hpp"
#include "hf/h5_file.hpp"
#include "hf/xdmf.hpp"
#include <cstdio>

namespace hf::lbm {

LbmOutput::LbmOutput(const std::string& run_dir, const std::string& case_text, const LbmCase& lc)
    : dir_(run_dir), h5_(run_dir + "/lbm.h5"), case_(lc) {
  H5File f = H5File::create(h5_);
  f.attribute("/", "solver", std::string("lbm_solver"));
  f.attribute("/", "version", version_text());
  f.attribute("/", "units",
              std::string("model units of the case, per unit thickness; rho_lu in lattice units"));
  f.attribute("/", "nx", std::int64_t(lc.params.nx));
  f.attribute("/", "ny", std::int64_t(lc.params.ny));
  f.attribute("/", "dx", lc.units->dx());
  f.attribute("/", "dt", lc.units->dt());
  f.attribute("/", "x0", lc.x0);
  f.attribute("/", "y0", lc.y0);
  f.attribute("/", "node_kinds", std::string("0 fluid, 1 wall, 2 particle, 3 closed pore"));
  f.attribute("/", "case", case_text);
  f.close();
}

template <typename T>
std::string LbmOutput::write(const Lattice<T>& lat, std::int64_t index, double t,
                             const std::vector<double>& forces) {
  const std::size_t nx = std::size_t(lat.nx()), ny = std::size_t(lat.ny()), n = nx * ny;
  lat.density_field(rho_);
  lat.velocity_field(ux_, uy_);
  lat.kind_field(kind_);
  p_.resize(n);
  u3_.resize(3 * n);
  const UnitConverter& u = *case_.units;
  for (std::size_t k = 0; k < n; ++k) {
    p_[k] = case_.gauge_pressure(rho_[k]);
    u3_[3 * k] = u.velocity_to_model(ux_[k]);
    u3_[3 * k + 1] = u.velocity_to_model(uy_[k]);
    u3_[3 * k + 2] = 0;
  }
  char name[32];
  std::snprintf(name, sizeof name, "%08lld", static_cast<long long>(index));
  const std::string g = std::string("/fields/") + name;
  H5File f = H5File::append(h5_);
  f.write(g + "/p", {ny, nx}, p_.data());
  f.write(g + "/u", {ny, nx, 3}, u3_.data());
  f.write(g + "/kind", {ny, nx}, kind_.data());
  f.write(g + "/rho_lu", {ny, nx}, rho_.data());
  if (!forces.empty()) f.write(g + "/particle_force", {forces.size() / 3, 3}, forces.data());
  f.attribute(g, "time", t);
  f.attribute(g, "step", std::int64_t(lat.time_step()));
  f.attribute(g, "injected_mass", u.mass_to_model(lat.injected_mass()));
  f.close();

  const std::string ref = "lbm.h5:" + g;
  const double dx = u.dx();
  const std::string grid = lattice_grid(
      std::string("lbm_") + name, nx, ny, dx, case_.x0 + 0.5 * dx, case_.y0 + 0.5 * dx,
      {{"p", ref + "/p"}, {"u", ref + "/u", 3}, {"kind", ref + "/kind", 1, "UChar", 1}}, t);
  steps_.push_back(grid);
  write_xdmf(dir_ + "/lbm.xmf", "lbm", steps_);
  return grid;
}

template std::string LbmOutput::write<float>(const Lattice<float>&, std::int64_t, double,
                                             const std::vector<double>&);
template std::string LbmOutput::write<double>(const Lattice<double>&, std::int64_t, double,
                                              const std::vector<double>&);

} // namespace hf::lbm
