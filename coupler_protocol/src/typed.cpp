#include "hf/cp/typed.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace hf::cp {

namespace {
void require_finite(const std::string& label, const char* name, const std::vector<double>& values,
                    std::size_t per_item) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw ProtocolError(label + ": " + name + " of item " + std::to_string(i / per_item) +
                          " is " + number_text(values[i]) + ", not a finite number");
}
} // namespace

void require_state(const std::string& label, const ParticleSet& p) {
  require_finite(label, "radius", p.radius, 1);
  require_finite(label, "x", p.x, 2);
  require_finite(label, "v", p.v, 2);
  require_finite(label, "omega", p.omega, 1);
}

void require_state(const std::string& label, const Kinematics& k) {
  require_finite(label, "x", k.x, 2);
  require_finite(label, "v", k.v, 2);
  require_finite(label, "omega", k.omega, 1);
}

void require_state(const std::string& label, const Forces& f) {
  require_finite(label, "force", f.force, 2);
  require_finite(label, "torque", f.torque, 1);
  require_finite(label, "drag", f.drag, 2);
  // A drag slows what it acts on: a negative one would feed the motion it damps.
  for (std::size_t i = 0; i < f.drag.size(); ++i)
    if (f.drag[i] < 0)
      throw ProtocolError(label + ": drag of item " + std::to_string(i / 2) + " is " +
                          number_text(f.drag[i]) + ", negative");
}

Message to_message(const Hello& h) {
  Message m = make_message(MessageType::Hello);
  m.set("role", h.role);
  m.set("name", h.name);
  m.set("version", h.version);
  m.set("capabilities", h.capabilities);
  return m;
}

Hello hello_from(const Message& m) {
  return Hello{m.text("role"), m.text("name"), m.text("version"), m.text("capabilities")};
}

Message to_message(const ParticleSet& p, const std::string& reason) {
  Message m = make_message(MessageType::Static);
  m.item_count = p.size();
  m.set("reason", reason);
  m.add_array("id", 1, p.id);
  m.add_array("radius", 1, p.radius);
  m.add_array("x", 2, p.x);
  m.add_array("v", 2, p.v);
  m.add_array("omega", 1, p.omega);
  return m;
}

ParticleSet particle_set_from(const Message& m) {
  ParticleSet set{m.array<std::uint64_t>("id", 1), m.array<double>("radius", 1),
                  m.array<double>("x", 2), m.array<double>("v", 2), m.array<double>("omega", 1)};
  // Every later message names particles by their place in this set; ids name them to people,
  // in outputs, and two particles with one id could not be told apart there.
  std::vector<std::uint64_t> ids = set.id;
  std::sort(ids.begin(), ids.end());
  const auto twin = std::adjacent_find(ids.begin(), ids.end());
  if (twin != ids.end())
    throw ProtocolError(m.label() + ": particle id " + std::to_string(*twin) +
                        " appears more than once");
  return set;
}

namespace {
// PROTOCOL.md section 6: per-particle rows in increasing index order. A repeated index read as
// given left the particle it stood in for frozen, with no error.
void require_increasing(const Message& m, const std::vector<std::uint32_t>& index) {
  for (std::size_t i = 1; i < index.size(); ++i)
    if (index[i] <= index[i - 1])
      throw ProtocolError(m.label() + ": index rows must increase, but row " + std::to_string(i) +
                          " has " + std::to_string(index[i]) + " after " +
                          std::to_string(index[i - 1]));
}
} // namespace

Message to_message(const Kinematics& k, MessageType type, std::uint64_t window) {
  Message m = make_message(type, false, window);
  m.item_count = k.size();
  m.add_array("index", 1, k.index);
  m.add_array("x", 2, k.x);
  m.add_array("v", 2, k.v);
  m.add_array("omega", 1, k.omega);
  return m;
}

Kinematics kinematics_from(const Message& m) {
  Kinematics k;
  kinematics_from(m, k);
  return k;
}

void kinematics_from(const Message& m, Kinematics& into) {
  m.array_into("index", 1, into.index);
  require_increasing(m, into.index);
  m.array_into("x", 2, into.x);
  m.array_into("v", 2, into.v);
  m.array_into("omega", 1, into.omega);
}

Message to_message(const Forces& f, MessageType type, std::uint64_t window) {
  Message m = make_message(type, false, window);
  m.item_count = f.size();
  m.add_array("index", 1, f.index);
  m.add_array("force", 2, f.force);
  m.add_array("torque", 1, f.torque);
  if (!f.drag.empty()) m.add_array("drag", 2, f.drag);
  return m;
}

Forces forces_from(const Message& m) {
  Forces f;
  forces_from(m, f);
  return f;
}

void forces_from(const Message& m, Forces& into) {
  m.array_into("index", 1, into.index);
  require_increasing(m, into.index);
  m.array_into("force", 2, into.force);
  m.array_into("torque", 1, into.torque);
  if (m.has_array("drag"))
    m.array_into("drag", 2, into.drag);
  else
    into.drag.clear();
}

} // namespace hf::cp
