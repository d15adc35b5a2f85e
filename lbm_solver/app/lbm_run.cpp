#include "lbm_run.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/errors.hpp"
#include "hf/interrupt.hpp"
#include "hf/number_text.hpp"
#include "hf/output_schema.hpp"
#include "hf/series_csv.hpp"
#include "hf/step_count.hpp"
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace hf::lbm {
namespace {

// Force and torque of every disc in model units, as (fx, fy, torque) rows.
template <typename T>
std::vector<double> disc_forces(const Lattice<T>& lat, const UnitConverter& u) {
  std::vector<double> out;
  out.reserve(3 * std::size_t(lat.disc_count()));
  for (int k = 0; k < lat.disc_count(); ++k) {
    const auto f = lat.force(k);
    out.push_back(u.force_to_model(f[0]));
    out.push_back(u.force_to_model(f[1]));
    out.push_back(u.torque_to_model(lat.torque(k)));
  }
  return out;
}

// interval: model time between outputs.
template <typename T>
int run_standalone_typed(const CaseFile& c, const LbmCase& lc, std::int64_t steps,
                         double interval) {
  const UnitConverter& u = *lc.units;
  auto lat = build_lattice<T>(lc);
  OutputSchedule outputs(interval, u.dt(), steps);
  const std::string dir = run_folder(c, "_lbm");
  make_run_folder(dir);
  LbmOutput out(dir, c.text(), lc);
  // Ctrl-C, SIGTERM or a closed output pipe from here on: a final output, then exit 0.
  const InterruptGuard guard;
  SeriesCsv series(dir + "/lbm_series.csv");
  series.add("time,step,max_mach,mass,injected_mass,region_pressure");
  for (int k = 0; k < lat->disc_count(); ++k) series.add(",fx%d,fy%d,torque%d", k, k, k);
  series.end_row();
  std::int64_t index = 0;
  out.write(*lat, index++, 0.0, {});
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  for (std::int64_t done = 0; done < steps;) {
    const std::int64_t chunk = std::min({lc.series_every, steps - done, outputs.next() - done});
    lat->reset_forces();
    lat->step(int(chunk));
    done += chunk;
    const double t = double(done) * u.dt();
    const auto forces = disc_forces(*lat, u);
    series.add("%.10g,%lld,%.6g,%.10g,%.10g,%.10g", t, static_cast<long long>(done),
               lat->health().max_mach, u.mass_to_model(lat->total_mass()),
               u.mass_to_model(lat->injected_mass()),
               lc.injection.mode == InjectionMode::None
                   ? 0.0
                   : u.pressure_to_model(lat->region_pressure() - d2q9::cs2 * lc.params.rho0));
    for (double f : forces) series.add(",%.10g", f);
    series.end_row();
    const bool stop = InterruptGuard::interrupted() && done < steps;
    if (outputs.due(done) || stop) out.write(*lat, index++, t, forces);
    if (stop) {
      std::printf("lbm: interrupted at step %lld of %lld (t = %.6g), after a final output\n",
                  static_cast<long long>(done), static_cast<long long>(steps), t);
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() > 2 || done == steps) {
      last = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      std::printf("step %lld/%lld  t=%.5g  Ma_max=%.4f  %.1f MLUPS\n", static_cast<long long>(done),
                  static_cast<long long>(steps), t, lat->health().max_mach,
                  el > 0 ? double(done) * lc.params.nx * lc.params.ny / el / 1e6 : 0.0);
      std::fflush(stdout);
    }
  }
  return 0;
}

template <typename T> class LbmParticipant : public cp::Participant {
public:
  void configure(const cp::CaseText& text, cp::Message& reply) override {
    const CaseFile c = CaseFile::from_text(text.text, text.name, text.overrides);
    c.allow_sections({"dem", "lbm", "coupling", "output"});
    case_ = read_lbm_case(c);
    print_derived(case_, std::cout);
    const UnitConverter& u = *case_.units;
    reply.set("dt", u.dt());
    reply.set("derived.tau", u.tau());
    reply.set("derived.dx", u.dx());
    reply.set("derived.mach", u.mach());
    reply.set("derived.reynolds", u.reynolds());
    reply.set("derived.sound_speed", u.dx() / (u.dt() * std::sqrt(3.0)));
    // Weakly compressible range: density within 10 % of the reference.
    reply.set("derived.pressure_limit", u.pressure_to_model(0.1 * d2q9::cs2 * case_.params.rho0));
    reply.set("derived.lattice",
              std::to_string(case_.params.nx) + "x" + std::to_string(case_.params.ny));
    run_dir_ = text.run_dir;
    case_text_ = c.text();
    lat_ = build_lattice<T>(case_);
  }

  void set_steps(double dt, std::int64_t steps_per_window, std::int64_t, double) override {
    if (!(std::abs(dt - case_.units->dt()) <= 1e-12 * case_.units->dt()))
      throw UsageError("the orchestrator imposes an LBM step of " + number_text(dt, 17) +
                       " but the lattice's is " + number_text(case_.units->dt(), 17) +
                       " (fixed by dx, tau and nu)");
    // The output is created only when the run really starts: a --check must not wipe a run.
    make_run_folder(run_dir_);
    out_ = std::make_unique<LbmOutput>(run_dir_, case_text_, case_);
    steps_per_window_ = steps_per_window;
  }

  bool owns_particles() const override { return false; }

  void receive_particles(const cp::ParticleSet& set) override {
    cp::require_state("STATIC", set);
    first_particle_ = lat_->disc_count();
    const LatticeParams& p = case_.params;
    std::vector<Disc> discs;
    for (std::size_t k = 0; k < set.size(); ++k) {
      const Disc d = disc_of(set.x[2 * k], set.x[2 * k + 1], set.v[2 * k], set.v[2 * k + 1],
                             set.omega[k], set.radius[k]);
      // A radius or place no disc of this lattice can have is a message at fault, not a state.
      if (!(d.radius > 0 && d.radius <= double(p.nx + p.ny)) || !on_lattice(d))
        throw cp::ProtocolError("STATIC: particle " + std::to_string(k) + " of radius " +
                                number_text(set.radius[k]) + " at (" + number_text(set.x[2 * k]) +
                                ", " + number_text(set.x[2 * k + 1]) +
                                ") is not a disc that fits on the lattice");
      discs.push_back(d);
    }
    for (const Disc& d : discs) lat_->add_disc(d);
    radius_ = set.radius;
    sent_ = discs;
    set_initial_state(*lat_, case_);
    if (case_.injection.mode != InjectionMode::None) lat_->set_injection(case_.injection);
  }

  cp::Message step(const cp::Message& m) override {
    cp::kinematics_from(m, kin_);
    cp::require_state(m.label(), kin_);
    // Before the moves: the fluid momentum of the nodes a move covers goes to the disc's sums,
    // part of this window's exchange as the refill of the nodes it uncovers is (Lallemand and
    // Luo 2003).
    lat_->reset_forces();
    present_.assign(radius_.size(), 0);
    for (std::size_t k = 0; k < kin_.size(); ++k) {
      const std::uint32_t i = kin_.index[k];
      if (i >= radius_.size())
        throw cp::ProtocolError("STEP: particle index " + std::to_string(i) + " out of range (" +
                                std::to_string(radius_.size()) + " particles)");
      const Disc d = disc_of(kin_.x[2 * k], kin_.x[2 * k + 1], kin_.v[2 * k], kin_.v[2 * k + 1],
                             kin_.omega[k], radius_[i]);
      check_particle(i, d, m.window);
      lat_->update_disc(first_particle_ + int(i), d);
      sent_[i] = d;
      present_[i] = 1;
    }
    // A particle left out has moved less than the orchestrator's tolerance since it was last sent
    // (PROTOCOL.md, STEP): it stays there, at rest, rather than drift on at the speed it had.
    for (std::size_t i = 0; i < radius_.size(); ++i) {
      Disc& d = sent_[i];
      if (present_[i] || (d.vx == 0.0 && d.vy == 0.0 && d.omega == 0.0)) continue;
      d.vx = d.vy = d.omega = 0.0;
      lat_->update_disc(first_particle_ + int(i), d);
    }
    lat_->step(int(steps_per_window_));
    const UnitConverter& u = *case_.units;
    // Only the particles that felt the fluid go back; the others have no fluid force (PROTOCOL.md).
    forces_.index.clear();
    forces_.force.clear();
    forces_.torque.clear();
    forces_.drag.clear();
    // Drag to model units: force per velocity and torque per angular velocity.
    const double per_velocity = u.dt() / u.dx(), per_rate = u.dt();
    for (std::size_t i = 0; i < radius_.size(); ++i) {
      const int k = first_particle_ + int(i);
      if (!lat_->felt_fluid(k)) continue;
      const auto f = lat_->force(k);
      const auto d = lat_->drag(k);
      forces_.index.push_back(std::uint32_t(i));
      forces_.force.insert(forces_.force.end(), {u.force_to_model(f[0]), u.force_to_model(f[1])});
      forces_.torque.push_back(u.torque_to_model(lat_->torque(k)));
      forces_.drag.insert(forces_.drag.end(), {u.force_to_model(d[0]) * per_velocity,
                                               u.torque_to_model(d[1]) * per_rate});
    }
    cp::Message r = cp::to_message(forces_, cp::MessageType::Result, m.window);
    r.set("t", double(lat_->time_step()) * u.dt());
    r.set("steps", std::int64_t(lat_->time_step()));
    r.set("max_mach", lat_->health().max_mach);
    r.set("active_nodes", lat_->active_nodes());
    if (case_.injection.mode != InjectionMode::None) {
      r.set("borehole_pressure",
            u.pressure_to_model(lat_->region_pressure() - d2q9::cs2 * case_.params.rho0));
      r.set("injected_mass", u.mass_to_model(lat_->injected_mass()));
    }
    return r;
  }

  std::string output(std::uint64_t, double t, std::int64_t index) override {
    // Every particle's force and torque, zero for those that felt no fluid.
    std::vector<double> f(3 * radius_.size(), 0.0);
    for (std::size_t k = 0; k < forces_.size(); ++k) {
      const std::size_t i = forces_.index[k];
      f[3 * i] = forces_.force[2 * k];
      f[3 * i + 1] = forces_.force[2 * k + 1];
      f[3 * i + 2] = forces_.torque[k];
    }
    return out_->write(*lat_, index, t, f);
  }

  void finish(const std::string&) override {}

private:
  // A state the DEM sends is a run-time fact, not a bad input: a particle outside the lattice or
  // faster than the fluid may move stops the run with what to change, in model units.
  void check_particle(std::uint32_t i, const Disc& d, std::uint64_t window) const {
    const UnitConverter& u = *case_.units;
    const LatticeParams& p = case_.params;
    // Every particle every window: the message is built only for a particle that fails.
    auto who = [&] {
      return "particle " + std::to_string(i) + " at the start of window " + std::to_string(window) +
             " ";
    };
    if (!on_lattice(d))
      throw RunError(who() + "is at (" + number_text(case_.x0 + d.x * u.dx()) + ", " +
                     number_text(case_.y0 + d.y * u.dx()) +
                     "), outside the lattice: the DEM let it through a wall or went unstable; "
                     "lower the DEM time step (dem.safety_factor) or check the walls");
    // Its fastest surface point, the spin's on the rim added to the centre's speed; sqrt, not
    // hypot, for every particle every window: a speed that overflows is inf, refused.
    const double speed = std::sqrt(d.vx * d.vx + d.vy * d.vy);
    const double mach = d2q9::mach_number(speed + std::abs(d.omega) * d.radius);
    if (!(mach <= p.max_mach))
      throw RunError(who() + "moves at " + number_text(u.velocity_to_model(speed)) +
                     " and spins at " + number_text(d.omega / u.dt()) + ", its surface at Mach " +
                     number_text(mach) + " on the lattice (limit " + number_text(p.max_mach) +
                     "): the fluid cannot follow it; lower the forces that drive it, or tau (a "
                     "shorter LBM step)");
  }

  // The centre within the lattice, its edges included (false for NaN).
  bool on_lattice(const Disc& d) const {
    const LatticeParams& p = case_.params;
    return d.x >= 0.0 && d.x <= p.nx && d.y >= 0.0 && d.y <= p.ny;
  }

  Disc disc_of(double x, double y, double vx, double vy, double omega, double r) const {
    const UnitConverter& u = *case_.units;
    Disc d;
    d.x = case_.to_lattice_x(x);
    d.y = case_.to_lattice_y(y);
    d.vx = u.velocity_to_lattice(vx);
    d.vy = u.velocity_to_lattice(vy);
    d.omega = omega * u.dt();
    d.radius = r / u.dx();
    d.motion = Motion::Moving;
    return d;
  }

  LbmCase case_;
  std::unique_ptr<Lattice<T>> lat_;
  std::unique_ptr<LbmOutput> out_;
  std::string run_dir_, case_text_;
  std::int64_t steps_per_window_ = 1;
  int first_particle_ = 0;
  std::vector<double> radius_;
  std::vector<Disc> sent_;            // per particle, the state last sent (lattice units)
  std::vector<std::uint8_t> present_; // per particle, in this window's STEP
  cp::Kinematics kin_;
  cp::Forces forces_;
};

// Reads the precision from the case before building the participant of that type.
class PrecisionDispatch : public cp::Participant {
public:
  void configure(const cp::CaseText& text, cp::Message& reply) override {
    const CaseFile c = CaseFile::from_text(text.text, text.name, text.overrides);
    const bool single = c.section("lbm", lbm_schema()).text("precision") == "float";
    if (single)
      impl_ = std::make_unique<LbmParticipant<float>>();
    else
      impl_ = std::make_unique<LbmParticipant<double>>();
    impl_->configure(text, reply);
  }
  void set_steps(double dt, std::int64_t n, std::int64_t w, double t0) override {
    impl_->set_steps(dt, n, w, t0);
  }
  bool owns_particles() const override { return false; }
  void receive_particles(const cp::ParticleSet& s) override { impl_->receive_particles(s); }
  cp::Message step(const cp::Message& m) override { return impl_->step(m); }
  std::string output(std::uint64_t w, double t, std::int64_t i) override {
    return impl_->output(w, t, i);
  }
  void finish(const std::string& reason) override {
    if (impl_) impl_->finish(reason);
  }

private:
  std::unique_ptr<cp::Participant> impl_;
};

} // namespace

void print_derived(const LbmCase& lc, std::ostream& out) {
  out << "lbm: lattice " << lc.params.nx << " x " << lc.params.ny << ", "
      << (lc.params.collision == Collision::Bgk ? "BGK" : "TRT") << ", "
      << (lc.single_precision ? "float" : "double") << ", " << lc.discs.size() << " discs\n";
  std::string s = lc.units->summary();
  for (std::size_t pos = 0, end; pos < s.size(); pos = end + 1) {
    end = s.find('\n', pos);
    if (end == std::string::npos) end = s.size();
    out << "lbm: " << s.substr(pos, end - pos) << "\n";
  }
}

int run_standalone(const CaseFile& c, bool check_only) {
  const LbmCase lc = read_lbm_case(c);
  print_derived(lc, std::cout);
  if (!(lc.end_time > 0))
    throw UsageError(c.name() + ": [lbm] end_time must be positive for a standalone run");
  const std::int64_t steps = step_count(c.name() + ": [lbm]", lc.end_time, lc.units->dt());
  std::cout << "lbm: " << steps << " steps to t = " << lc.end_time << "\n";
  // [output] is read before --check returns, so that a check refuses what the run would.
  const double interval_in = c.section("output", output_schema()).real("interval");
  const double interval = interval_in > 0 ? interval_in : lc.end_time / 10;
  if (check_only) return 0;
  return lc.single_precision ? run_standalone_typed<float>(c, lc, steps, interval)
                             : run_standalone_typed<double>(c, lc, steps, interval);
}

std::unique_ptr<cp::Participant> make_participant() {
  return std::make_unique<PrecisionDispatch>();
}

} // namespace hf::lbm
