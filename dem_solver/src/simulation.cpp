#include "hf/dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "hf/dem/critical_step.hpp"
#include "hf/dem/neighbor_grid.hpp"
#include "hf/errors.hpp"
#include "hf/number_text.hpp"

namespace hf::dem {

void SimulationParams::validate() const {
  if (!(time_step >= 0.0))
    throw UsageError("time_step must be >= 0 (got " + number_text(time_step) + ")");
  if (!(safety_factor > 0.0 && safety_factor <= 1.0))
    throw UsageError("safety_factor must be in (0, 1] (got " + number_text(safety_factor) + ")");
  if (!(local_damping >= 0.0 && local_damping < 1.0))
    throw UsageError("local_damping must be in [0, 1) (got " + number_text(local_damping) + ")");
  if (!(skin >= 0.0)) throw UsageError("skin must be >= 0 (got " + number_text(skin) + ")");
  if (energy_every < 0)
    throw UsageError("energy_every must be >= 0 (got " + std::to_string(energy_every) + ")");
}

System::System(Particles particles, ContactLaw law, SimulationParams params)
    : p_(std::move(particles)), law_(law), params_(params) {
  law_.validate();
  params_.validate();
  if (p_.size() == 0) throw UsageError("the system has no particles");
  if (p_.size() > 0xffffffffu) throw UsageError("too many particles for 32-bit indices");
  skin_ = params_.skin > 0.0 ? params_.skin : 0.3 * p_.min_radius();
}

System::System(SystemState s)
    : p_(std::move(s.particles)), law_(s.law), params_(s.params), bonds_(std::move(s.bonds)),
      pairs_(std::move(s.pairs)), walls_(std::move(s.walls)),
      wall_contacts_(std::move(s.wall_contacts)), events_(std::move(s.events)),
      energy_history_(std::move(s.energy_history)), x_ref_(std::move(s.x_ref)),
      y_ref_(std::move(s.y_ref)), wall_ref_x_(std::move(s.wall_ref_x)),
      wall_ref_y_(std::move(s.wall_ref_y)), skin_(s.skin), dt_(s.dt), time_base_(s.time_base),
      step_(s.step), step_base_(s.step_base), dissipated_(s.dissipated), released_(s.released),
      formed_(s.formed), external_work_(s.external_work) {
  law_.validate();
  params_.validate();
  const std::size_t n = p_.size();
  if (n == 0) throw UsageError("checkpoint: the system has no particles");
  if (wall_contacts_.size() != walls_.size() || !(skin_ > 0.0) ||
      (s.forces_ready &&
       (x_ref_.size() != n || y_ref_.size() != n || wall_ref_x_.size() != walls_.size() ||
        wall_ref_y_.size() != walls_.size())))
    throw UsageError("checkpoint: inconsistent array sizes or skin");
  for (const Bond& b : bonds_)
    if (b.i >= n || b.j >= n) throw UsageError("checkpoint: bond index out of range");
  for (const ContactPair& c : pairs_)
    if (c.i >= n || c.j >= n) throw UsageError("checkpoint: contact index out of range");
  for (const Wall& w : walls_) w.validate();
  pairs_sorted_ =
      std::is_sorted(pairs_.begin(), pairs_.end(), [](const ContactPair& a, const ContactPair& b) {
        return pair_key(a.i, a.j) < pair_key(b.i, b.j);
      });
  dirty_ = !s.forces_ready;
}

SystemState System::state() const {
  SystemState s;
  s.particles = p_;
  s.law = law_;
  s.params = params_;
  s.bonds = bonds_;
  s.pairs = pairs_;
  s.walls = walls_;
  s.wall_contacts = wall_contacts_;
  s.events = events_;
  s.energy_history = energy_history_;
  s.x_ref = x_ref_;
  s.y_ref = y_ref_;
  s.wall_ref_x = wall_ref_x_;
  s.wall_ref_y = wall_ref_y_;
  s.skin = skin_;
  s.dt = dt_;
  s.time_base = time_base_;
  s.step = step_;
  s.step_base = step_base_;
  s.dissipated = dissipated_;
  s.released = released_;
  s.formed = formed_;
  s.external_work = external_work_;
  s.forces_ready = !dirty_;
  return s;
}

std::size_t System::bond_close_pairs(const BondParams& params, double gap_tolerance) {
  std::vector<Bond> more = make_bonds(p_, params, gap_tolerance);
  const std::size_t n = more.size();
  bonds_.insert(bonds_.end(), more.begin(), more.end());
  dirty_ = true;
  return n;
}

void System::set_bonds(std::vector<Bond> bonds) {
  for (const Bond& b : bonds)
    if (b.i >= p_.size() || b.j >= p_.size() || b.i == b.j)
      throw UsageError("bond between particles " + std::to_string(b.i) + " and " +
                       std::to_string(b.j) + ": index out of range or repeated (" +
                       std::to_string(p_.size()) + " particles)");
  bonds_ = std::move(bonds);
  dirty_ = true;
}

void System::add_wall(const Wall& wall) {
  wall.validate();
  walls_.push_back(wall);
  wall_contacts_.emplace_back();
  dirty_ = true;
}

double System::critical_time_step() {
  if (dirty_) rebuild_lists();
  return estimate_critical_step(
             StabilityInputs{&p_, &bonds_, &pairs_, &walls_, &wall_contacts_, &law_})
      .critical;
}

void System::set_time_step(double dt) {
  const double crit = critical_time_step();
  const double allowed = params_.safety_factor * crit;
  if (!(dt > 0.0) || dt > allowed) {
    std::ostringstream msg;
    msg.precision(6);
    msg << "time step " << dt << " refused: the critical step is " << crit
        << " and the safety factor " << params_.safety_factor << " allows at most " << allowed
        << "; lower the time step";
    throw UsageError(msg.str());
  }
  time_base_ = time();
  step_base_ = step_;
  dt_ = dt;
}

double System::time_step() {
  if (dt_ == 0.0) prepare();
  return dt_;
}

void System::prepare() {
  if (dt_ == 0.0) {
    if (params_.time_step > 0.0)
      set_time_step(params_.time_step);
    else
      set_time_step(params_.safety_factor * critical_time_step());
  }
  if (dirty_) {
    rebuild_lists();
    compute_forces(0.0); // the state has not moved: no spring increment, no dissipation
    dirty_ = false;
    if (params_.energy_every > 0 && energy_history_.empty())
      energy_history_.push_back(EnergySample{time(), step_, energy(), broken_bonds()});
  }
}

void System::rebuild_lists() {
  // A blown-up state must stop here, before it is binned into cells.
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.y[i]))
      throw RunError("particle " + std::to_string(p_.id[i]) +
                     " has a non-finite position at step " + std::to_string(step_) +
                     ": the run is unstable; lower the time step or check "
                     "the stiffnesses");
  bonded_keys_.clear();
  for (const Bond& b : bonds_)
    bonded_keys_.push_back(pair_key(std::min(b.i, b.j), std::max(b.i, b.j)));
  std::sort(bonded_keys_.begin(), bonded_keys_.end());

  if (!pairs_sorted_) {
    std::sort(pairs_.begin(), pairs_.end(), [](const ContactPair& a, const ContactPair& b) {
      return pair_key(a.i, a.j) < pair_key(b.i, b.j);
    });
    pairs_sorted_ = true;
  }
  find_close_pairs(p_, skin_, 0.0, keys_);
  std::vector<ContactPair> fresh;
  fresh.reserve(keys_.size());
  auto bonded = bonded_keys_.begin();
  auto old = pairs_.begin();
  for (std::uint64_t k : keys_) {
    while (bonded != bonded_keys_.end() && *bonded < k) ++bonded;
    if (bonded != bonded_keys_.end() && *bonded == k) continue; // bonded pairs are no contacts
    while (old != pairs_.end() && pair_key(old->i, old->j) < k) ++old;
    if (old != pairs_.end() && pair_key(old->i, old->j) == k)
      fresh.push_back(*old); // keeps the tangential history
    else
      fresh.push_back(make_contact_pair(law_, p_, static_cast<std::uint32_t>(k >> 32),
                                        static_cast<std::uint32_t>(k)));
  }
  pairs_.swap(fresh);

  for (std::size_t w = 0; w < walls_.size(); ++w)
    build_wall_contacts(walls_[w], p_, law_, skin_, wall_contacts_[w]);
  x_ref_ = p_.x;
  y_ref_ = p_.y;
  wall_ref_x_.resize(walls_.size());
  wall_ref_y_.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    wall_ref_x_[w] = walls_[w].px;
    wall_ref_y_[w] = walls_[w].py;
  }
  ++rebuilds_;
}

void System::compute_forces(double dt_increment) {
  std::fill(p_.fx.begin(), p_.fx.end(), 0.0);
  std::fill(p_.fy.begin(), p_.fy.end(), 0.0);
  std::fill(p_.tq.begin(), p_.tq.end(), 0.0);
  const std::size_t before = events_.size();
  if (!bonds_.empty()) released_ += add_bond_forces(bonds_, p_, time(), events_);
  dissipated_ += add_contact_forces(pairs_, p_, law_.friction, dt_increment);
  // A broken pair becomes an ordinary contact from the next step on: it joins the contact list at
  // its end, which the next rebuild sorts back. What it holds as it forms is booked in `formed`.
  if (events_.size() > before) {
    std::vector<ContactPair> formed;
    for (std::size_t e = before; e < events_.size(); ++e)
      formed.push_back(make_contact_pair(law_, p_, std::min(events_[e].i, events_[e].j),
                                         std::max(events_[e].i, events_[e].j)));
    formed_ += contact_energy(formed, p_);
    pairs_.insert(pairs_.end(), formed.begin(), formed.end());
    pairs_sorted_ = false;
  }
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    dissipated_ += add_wall_forces(walls_[w], wall_contacts_[w], p_, dt_increment, external_work_);
    update_servo(walls_[w], wall_contacts_[w], dt_);
  }
}

void System::step(std::int64_t n) {
  if (n < 0) throw UsageError("step count must be >= 0 (got " + std::to_string(n) + ")");
  prepare();
  const double half = 0.5 * dt_;
  const double alpha = params_.local_damping;
  const double half_skin = 0.5 * skin_;
  KickTally tally;
  for (std::int64_t s = 0; s < n; ++s) {
    kick(p_, half, alpha, tally);
    const double d2 = drift(p_, dt_, x_ref_.data(), y_ref_.data());
    double wall_shift = 0.0;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      Wall& wall = walls_[w];
      wall.px += wall.vx * dt_;
      wall.py += wall.vy * dt_;
      wall.shift_x += wall.vx * dt_;
      wall.shift_y += wall.vy * dt_;
      wall_shift =
          std::max(wall_shift, std::hypot(wall.px - wall_ref_x_[w], wall.py - wall_ref_y_[w]));
    }
    ++step_;
    // Lists stay valid while no two bodies have closed in by more than the skin.
    if (d2 > half_skin * half_skin || std::sqrt(d2) + wall_shift > skin_) rebuild_lists();
    compute_forces(dt_);
    kick(p_, half, alpha, tally);
    if (params_.energy_every > 0 && step_ % params_.energy_every == 0) {
      dissipated_ += tally.damping;
      external_work_ += tally.fluid_work + tally.constraint_work;
      tally = KickTally{};
      energy_history_.push_back(EnergySample{time(), step_, energy(), broken_bonds()});
    }
    if ((step_ & 1023) == 0 || s + 1 == n) {
      for (std::size_t i = 0; i < p_.size(); ++i)
        if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.y[i]) || !std::isfinite(p_.vx[i]) ||
            !std::isfinite(p_.vy[i]) || !std::isfinite(p_.omega[i]))
          throw RunError("particle " + std::to_string(p_.id[i]) +
                         " has a non-finite state at step " + std::to_string(step_) +
                         " (t = " + number_text(time()) +
                         "): the run is unstable; lower the time step or check the stiffnesses");
      // A state can stay finite while the energies it implies overflow (stiff springs). Summing
      // every contact and bond costs a step's worth, so not at every call's end (a coupled run
      // calls once per window); every output checks its energies anyway.
      if ((step_ & 1023) == 0 && !std::isfinite(energy().total()))
        throw RunError("the energy overflowed at step " + std::to_string(step_) +
                       " (t = " + number_text(time()) +
                       "): the run is unstable; lower the time step (dem.safety_factor) or check "
                       "the stiffnesses");
    }
  }
  dissipated_ += tally.damping;
  external_work_ += tally.fluid_work + tally.constraint_work;
}

EnergyBudget System::energy() const {
  EnergyBudget e;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    e.kinetic += 0.5 * p_.m[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i]);
    e.rotational += 0.5 * p_.inertia[i] * p_.omega[i] * p_.omega[i];
  }
  e.bond = bond_energy(bonds_, p_);
  e.contact = contact_energy(pairs_, p_);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    e.contact += wall_contact_energy(walls_[w], wall_contacts_[w], p_);
  e.dissipated = dissipated_;
  e.released = released_;
  e.formed = formed_;
  e.external_work = external_work_;
  return e;
}

std::size_t System::touching_pairs() const {
  std::size_t n = 0;
  for (const ContactPair& c : pairs_) {
    const double dx = p_.x[c.j] - p_.x[c.i], dy = p_.y[c.j] - p_.y[c.i];
    const double rs = p_.r[c.i] + p_.r[c.j];
    if (dx * dx + dy * dy < rs * rs) ++n;
  }
  return n;
}

double System::coordination_number() const {
  return 2.0 * static_cast<double>(touching_pairs() + bonds_.size()) /
         static_cast<double>(p_.size());
}

} // namespace hf::dem
