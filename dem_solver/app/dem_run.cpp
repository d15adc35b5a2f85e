#include "dem_run.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/errors.hpp"
#include "hf/interrupt.hpp"
#include "hf/output_schema.hpp"
#include "hf/step_count.hpp"
#include <chrono>
#include <cmath>
#include <iostream>

namespace hf::dem {
namespace {

// Fluid (or any external) force plus gravity, held over the next steps.
void apply_external(System& sys, const std::array<double, 2>& g, const std::vector<double>& fx,
                    const std::vector<double>& fy, const std::vector<double>& tq) {
  Particles& p = sys.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.fx_fluid[i] = (fx.empty() ? 0 : fx[i]) + p.m[i] * g[0];
    p.fy_fluid[i] = (fy.empty() ? 0 : fy[i]) + p.m[i] * g[1];
    p.tq_fluid[i] = tq.empty() ? 0 : tq[i];
  }
}

// The fluid's instantaneous drag about the velocities the LBM used (`v0`, the state at the start
// of the window the forces come from): the force acting is F - D (v - v0), so F + D v0 is held
// and -D v integrated implicitly.
void apply_drag(System& sys, const cp::Forces& f, const WindowStart& v0) {
  Particles& p = sys.particles();
  for (std::size_t k = 0; k < f.size(); ++k) {
    const std::uint32_t i = f.index[k];
    const double d = f.drag[2 * k], dr = f.drag[2 * k + 1];
    p.drag[i] = d, p.drag_rotation[i] = dr;
    p.fx_fluid[i] += d * v0.vx[i];
    p.fy_fluid[i] += d * v0.vy[i];
    p.tq_fluid[i] += dr * v0.omega[i];
  }
}

} // namespace

void print_derived(const DemCase& dc, std::ostream& out) {
  System& sys = *dc.system;
  const Particles& p = sys.particles();
  out << "dem: " << p.size() << " particles, radii " << p.min_radius() << " to " << p.max_radius()
      << ", " << dc.bonds_made << " bonds, " << sys.walls().size() << " walls\n"
      << "dem: critical step " << sys.critical_time_step() << ", safety factor "
      << sys.params().safety_factor << ", step " << sys.time_step() << "\n";
}

int run_standalone(const CaseFile& c, bool check_only) {
  DemCase dc = read_dem_case(c);
  print_derived(dc, std::cout);
  if (!(dc.end_time > 0))
    throw UsageError(c.name() + ": [dem] end_time must be positive for a standalone run");
  System& sys = *dc.system;
  const double dt = sys.time_step();
  const std::int64_t steps = step_count(c.name() + ": [dem]", dc.end_time, dt);
  std::cout << "dem: " << steps << " steps to t = " << dc.end_time << "\n";
  // [output] is read before --check returns, so that a check refuses what the run would.
  const double interval_in = c.section("output", output_schema()).real("interval");
  const double interval = interval_in > 0 ? interval_in : dc.end_time / 10;
  if (check_only) return 0;
  OutputSchedule outputs(interval, dt, steps);
  const std::string dir = run_folder(c, "_dem");
  make_run_folder(dir);
  DemOutput out(dir, c.text());
  // Ctrl-C, SIGTERM or a closed output pipe from here on: a final output, then exit 0.
  const InterruptGuard guard;
  apply_external(sys, dc.gravity, {}, {}, {});
  std::int64_t index = 0;
  out.write(sys, index++, sys.time(), {}, {});
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  for (std::int64_t done = 0; done < steps;) {
    const std::int64_t chunk = std::min({dc.series_every, steps - done, outputs.next() - done});
    sys.step(chunk);
    done += chunk;
    out.series(sys, dc.grips);
    const bool stop = InterruptGuard::interrupted() && done < steps;
    if (outputs.due(done) || stop) out.write(sys, index++, sys.time(), {}, {});
    if (stop) {
      std::printf("dem: interrupted at step %lld of %lld (t = %.6g), after a final output\n",
                  static_cast<long long>(done), static_cast<long long>(steps), sys.time());
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() > 2 || done == steps) {
      last = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      std::printf("step %lld/%lld  t=%.5g  broken=%lld  KE=%.4g  %.3g particle-steps/s\n",
                  static_cast<long long>(done), static_cast<long long>(steps), sys.time(),
                  static_cast<long long>(sys.broken_bonds()), sys.energy().kinetic,
                  el > 0 ? double(done) * double(sys.particles().size()) / el : 0.0);
      std::fflush(stdout);
    }
  }
  out.close();
  return 0;
}

void DemParticipant::configure(const cp::CaseText& text, cp::Message& reply) {
  const CaseFile c = CaseFile::from_text(text.text, text.name, text.overrides);
  c.allow_sections({"dem", "lbm", "coupling", "output"});
  case_ = read_dem_case(c);
  print_derived(case_, std::cout);
  System& sys = *case_.system;
  // The case's own step, if it sets one (at most the stable step: set_time_step saw to it), is the
  // largest the orchestrator may impose; it used to take the stable step over it.
  reply.set("dt_stable", sys.params().time_step > 0.0
                             ? sys.time_step()
                             : sys.params().safety_factor * sys.critical_time_step());
  reply.set("derived.particles", std::int64_t(sys.particles().size()));
  reply.set("derived.bonds", std::int64_t(case_.bonds_made));
  reply.set("derived.critical_step", sys.critical_time_step());
  reply.set("derived.safety_factor", sys.params().safety_factor);
  if (case_.bond_tensile_strength > 0)
    reply.set("derived.breakdown_pressure", case_.bond_tensile_strength);
  run_dir_ = text.run_dir;
  case_text_ = c.text();
}

void DemParticipant::set_steps(double dt, std::int64_t steps_per_window, std::int64_t, double) {
  case_.system->set_time_step(dt);
  // The output is created only when the run really starts: a --check must not wipe a run.
  make_run_folder(run_dir_);
  out_ = std::make_unique<DemOutput>(run_dir_, case_text_);
  steps_per_window_ = steps_per_window;
  const std::size_t n = case_.system->particles().size();
  fluid_fx_.assign(n, 0), fluid_fy_.assign(n, 0), fluid_tq_.assign(n, 0);
}

cp::ParticleSet DemParticipant::particles() {
  const Particles& p = case_.system->particles();
  cp::ParticleSet s;
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.id.push_back(std::uint64_t(p.id[i]));
    s.radius.push_back(p.r[i]);
    s.x.push_back(p.x[i]), s.x.push_back(p.y[i]);
    s.v.push_back(p.vx[i]), s.v.push_back(p.vy[i]);
    s.omega.push_back(p.omega[i]);
  }
  // The LBM starts from this state: the first "moved" is measured from it.
  initial_.index.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) initial_.index[i] = std::uint32_t(i);
  initial_.x = s.x, initial_.v = s.v, initial_.omega = s.omega;
  return s;
}

cp::Message DemParticipant::step(const cp::Message& m) {
  System& sys = *case_.system;
  const std::size_t n = sys.particles().size();
  cp::forces_from(m, forces_);
  cp::require_state(m.label(), forces_);
  // Particles absent from the message border no fluid: they get no fluid force.
  std::fill(fluid_fx_.begin(), fluid_fx_.end(), 0.0);
  std::fill(fluid_fy_.begin(), fluid_fy_.end(), 0.0);
  std::fill(fluid_tq_.begin(), fluid_tq_.end(), 0.0);
  for (std::size_t k = 0; k < forces_.size(); ++k) {
    const std::uint32_t i = forces_.index[k];
    if (i >= n)
      throw cp::ProtocolError("STEP: particle index " + std::to_string(i) + " out of range (" +
                              std::to_string(n) + " particles)");
    fluid_fx_[i] = forces_.force[2 * k], fluid_fy_[i] = forces_.force[2 * k + 1];
    fluid_tq_[i] = forces_.torque[k];
  }
  // Velocities at the start of each of the last two windows: the parallel scheme's forces are one
  // window old.
  Particles& p = sys.particles();
  WindowStart& start = starts_[m.window % 2];
  start.vx = p.vx, start.vy = p.vy, start.omega = p.omega;
  apply_external(sys, case_.gravity, fluid_fx_, fluid_fy_, fluid_tq_);
  std::fill(p.drag.begin(), p.drag.end(), 0.0);
  std::fill(p.drag_rotation.begin(), p.drag_rotation.end(), 0.0);
  if (!forces_.drag.empty()) {
    const std::int64_t w = m.integer("forces_window");
    // Window 0 has no window before it: -1 would read a start that was never stored.
    if (w < 0 || (w != std::int64_t(m.window) && w + 1 != std::int64_t(m.window)))
      throw cp::ProtocolError("STEP: forces of window " + std::to_string(w) + " for window " +
                              std::to_string(m.window) + " (only this one or the one before)");
    apply_drag(sys, forces_, starts_[w % 2]);
  }
  const std::int64_t before = sys.step_count();
  sys.step(steps_per_window_);
  if (sys.step_count() / case_.series_every != before / case_.series_every)
    out_->series(sys, case_.grips);
  double kinetic = 0;
  kin_.index.resize(n);
  kin_.x.resize(2 * n), kin_.v.resize(2 * n), kin_.omega.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    kin_.index[i] = std::uint32_t(i);
    kin_.x[2 * i] = p.x[i], kin_.x[2 * i + 1] = p.y[i];
    kin_.v[2 * i] = p.vx[i], kin_.v[2 * i + 1] = p.vy[i];
    kin_.omega[i] = p.omega[i];
    kinetic += 0.5 * p.m[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
  }
  // Asked for the moved ones only: those that felt the fluid, and those that moved further.
  const cp::Kinematics* sent = &kin_;
  if (m.meta.count("send_moved")) {
    if (!filter_set_) to_orchestrator_.reset(initial_, m.number("send_moved"));
    filter_set_ = true;
    if (m.meta.count("forces_window")) to_orchestrator_.felt(forces_);
    sent = &to_orchestrator_.select(kin_);
  }
  cp::Message r = cp::to_message(*sent, cp::MessageType::Result, m.window);
  r.set("t", sys.time());
  r.set("steps", std::int64_t(sys.step_count()));
  r.set("broken_bonds", std::int64_t(sys.broken_bonds()));
  r.set("kinetic_energy", kinetic);
  return r;
}

std::string DemParticipant::output(std::uint64_t, double t, std::int64_t index) {
  return out_->write(*case_.system, index, t, fluid_fx_, fluid_fy_);
}

void DemParticipant::finish(const std::string& reason) {
  if (!out_) return;
  // A row for the last step, as a standalone run ends with, however few steps the run took (a
  // row every series_every steps alone left a shorter run an empty file). Not after a failure:
  // that state is not one to report.
  if (reason != "abort") out_->series(*case_.system, case_.grips);
  out_->close();
}

} // namespace hf::dem
