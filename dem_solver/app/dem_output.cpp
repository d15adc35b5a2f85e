#include "dem_output.hpp"
#include "hf/command_line.hpp"
#include "hf/errors.hpp"
#include "hf/h5_file.hpp"
#include "hf/series_csv.hpp"
#include "hf/xdmf.hpp"
#include <cmath>
#include <cstdio>
#include <string>

namespace hf::dem {

DemOutput::DemOutput(const std::string& run_dir, const std::string& case_text)
    : dir_(run_dir), h5_(run_dir + "/dem.h5") {
  H5File f = H5File::create(h5_);
  f.attribute("/", "solver", std::string("dem_solver"));
  f.attribute("/", "version", version_text());
  f.attribute("/", "units", std::string("model units of the case, per unit thickness"));
  f.attribute("/", "case", case_text);
  f.close();
  series_ = std::make_unique<SeriesCsv>(run_dir + "/dem_series.csv");
}

DemOutput::~DemOutput() {
  close();
}

void DemOutput::close() {
  series_.reset();
}

void DemOutput::series(System& sys, const std::vector<Grip>& grips) {
  if (!series_ || sys.step_count() == last_series_step_) return;
  if (last_series_step_ < 0) {
    // The header waits for the first row: only then are the walls and grips known.
    series_->add("time,step,kinetic,rotational,bond,contact,dissipated,released,"
                 "formed,external_work,broken_bonds");
    for (std::size_t w = 0; w < sys.walls().size(); ++w)
      series_->add(",wall%zu_shift_x,wall%zu_shift_y,wall%zu_stress", w, w, w);
    for (std::size_t g = 0; g < grips.size(); ++g) series_->add(",grip%zu_fx,grip%zu_fy", g, g);
    series_->end_row();
  }
  last_series_step_ = sys.step_count();
  const EnergyBudget e = sys.energy();
  // Never a non-finite row: the run stops here with what to change.
  if (!std::isfinite(e.total()) || !std::isfinite(e.balance()))
    throw RunError("dem: unstable: the energy overflowed at step " +
                   std::to_string(sys.step_count()) + " (t = " + std::to_string(sys.time()) +
                   "); lower the time step (dem.safety_factor) or check the stiffnesses");
  series_->add("%.10g,%lld,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%lld", sys.time(),
               static_cast<long long>(sys.step_count()), e.kinetic, e.rotational, e.bond, e.contact,
               e.dissipated, e.released, e.formed, e.external_work,
               static_cast<long long>(sys.broken_bonds()));
  for (const Wall& w : sys.walls())
    series_->add(",%.10g,%.10g,%.10g", w.shift_x, w.shift_y, w.normal_stress);
  // The force the sample exerts on a grip: the reaction its particles' held motion takes.
  const Particles& p = sys.particles();
  for (const Grip& g : grips) {
    double fx = 0, fy = 0;
    for (std::uint32_t i : g.particles) fx += p.fx[i], fy += p.fy[i];
    series_->add(",%.10g,%.10g", fx, fy);
  }
  series_->end_row();
}

std::string DemOutput::write(const System& sys, std::int64_t index, double t,
                             const std::vector<double>& fluid_fx,
                             const std::vector<double>& fluid_fy) {
  const Particles& p = sys.particles();
  const std::size_t n = p.size();
  char name[32];
  std::snprintf(name, sizeof name, "%08lld", static_cast<long long>(index));
  const std::string g = std::string("/particles/") + name;
  std::vector<double> xy(2 * n), v(3 * n), u(3 * n), ff(3 * n);
  std::vector<std::int64_t> conn(n);
  for (std::size_t i = 0; i < n; ++i) {
    xy[2 * i] = p.x[i], xy[2 * i + 1] = p.y[i];
    v[3 * i] = p.vx[i], v[3 * i + 1] = p.vy[i], v[3 * i + 2] = 0;
    u[3 * i] = p.displacement_x(i), u[3 * i + 1] = p.displacement_y(i), u[3 * i + 2] = 0;
    ff[3 * i] = fluid_fx.empty() ? 0 : fluid_fx[i];
    ff[3 * i + 1] = fluid_fy.empty() ? 0 : fluid_fy[i];
    ff[3 * i + 2] = 0;
    conn[i] = std::int64_t(i);
  }
  const auto& bonds = sys.bonds();
  std::vector<std::int64_t> pairs(2 * bonds.size());
  std::vector<double> tensile(bonds.size()), shear(bonds.size());
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    pairs[2 * b] = bonds[b].i, pairs[2 * b + 1] = bonds[b].j;
    const BondState st = bond_state(bonds[b], p);
    tensile[b] = st.tensile_stress, shear[b] = st.shear_stress;
  }
  const auto& ev = sys.fracture_events();
  std::vector<double> et(ev.size()), exy(2 * ev.size()), een(ev.size());
  std::vector<std::int64_t> eid(2 * ev.size());
  std::vector<std::uint8_t> emode(ev.size());
  for (std::size_t k = 0; k < ev.size(); ++k) {
    et[k] = ev[k].time, exy[2 * k] = ev[k].x, exy[2 * k + 1] = ev[k].y, een[k] = ev[k].energy;
    eid[2 * k] = ev[k].id_i, eid[2 * k + 1] = ev[k].id_j;
    emode[k] = ev[k].mode == FractureMode::Tensile ? 0 : 1;
  }

  H5File f = H5File::append(h5_);
  f.write(g + "/x", {n, 2}, xy.data());
  f.write(g + "/v", {n, 3}, v.data());
  f.write(g + "/displacement", {n, 3}, u.data());
  f.write(g + "/fluid_force", {n, 3}, ff.data());
  f.write(g + "/r", {n}, p.r.data());
  f.write(g + "/omega", {n}, p.omega.data());
  f.write(g + "/id", {n}, p.id.data());
  f.write(g + "/conn", {n}, conn.data());
  f.write(g + "/bonds", {bonds.size(), 2}, pairs.data());
  f.write(g + "/bond_stress", {bonds.size()}, tensile.data());
  f.write(g + "/bond_shear_stress", {bonds.size()}, shear.data());
  f.attribute(g, "time", t);
  f.attribute(g, "step", std::int64_t(sys.step_count()));
  f.attribute(g, "broken_bonds", std::int64_t(sys.broken_bonds()));
  // The event table: time, position, the two particle ids, mode (0 tensile, 1 shear), energy.
  f.write("/events/time", {ev.size()}, et.data());
  f.write("/events/x", {ev.size(), 2}, exy.data());
  f.write("/events/ids", {ev.size(), 2}, eid.data());
  f.write("/events/mode", {ev.size()}, emode.data());
  f.write("/events/energy", {ev.size()}, een.data());
  f.attribute("/events", "mode_codes", std::string("0 tensile, 1 shear"));
  f.close();

  const std::string ref = "dem.h5:" + g;
  const std::string particles = points_grid("particles", n, ref + "/x", ref + "/conn",
                                            {{"radius", ref + "/r"},
                                             {"id", ref + "/id", 1, "Int"},
                                             {"v", ref + "/v", 3},
                                             {"displacement", ref + "/displacement", 3},
                                             {"fluid_force", ref + "/fluid_force", 3}});
  // No bonds, no bonds grid: ParaView's XDMF reader (the legacy one) fails on a topology of no
  // elements, at every step, and then shows no particles either.
  std::vector<std::string> grids = {particles};
  if (!bonds.empty())
    grids.push_back(polyline_grid("bonds", n, bonds.size(), ref + "/x", ref + "/bonds",
                                  {{"bond_stress", ref + "/bond_stress", 1, "Float", 8, true}}));
  const std::string grid = spatial_collection(std::string("dem_") + name, grids, t);
  steps_.push_back(grid);
  write_xdmf(dir_ + "/dem.xmf", "dem", steps_);
  return grid;
}

} // namespace hf::dem
