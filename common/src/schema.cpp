#include "hf/schema.hpp"
#include <cmath>
#include <sstream>

namespace hf {

Param Param::real(std::string key, std::string unit, std::string doc) {
  Param p;
  p.key = std::move(key);
  p.type = ParamType::Real;
  p.unit = std::move(unit);
  p.doc = std::move(doc);
  return p;
}

Param Param::integer(std::string key, std::string doc) {
  Param p;
  p.key = std::move(key);
  p.type = ParamType::Integer;
  p.unit = "1";
  p.doc = std::move(doc);
  // The readers keep counts in int: a larger value would wrap round (nx = 2^32 + 2 gave 2).
  p.min = double(std::numeric_limits<std::int32_t>::min());
  p.max = double(std::numeric_limits<std::int32_t>::max());
  return p;
}

Param Param::text(std::string key, std::string doc, std::vector<std::string> choices) {
  Param p;
  p.key = std::move(key);
  p.type = ParamType::Text;
  p.doc = std::move(doc);
  p.choices = std::move(choices);
  return p;
}

Param Param::boolean(std::string key, std::string doc) {
  Param p;
  p.key = std::move(key);
  p.type = ParamType::Boolean;
  p.doc = std::move(doc);
  return p;
}

Param Param::reals(std::string key, std::string unit, std::string doc, std::size_t size) {
  Param p = real(std::move(key), std::move(unit), std::move(doc));
  p.type = ParamType::RealList;
  p.list_size = size;
  return p;
}

Param& Param::def(std::string toml_literal) {
  default_value = std::move(toml_literal);
  return *this;
}
Param& Param::above(double v) {
  min = v;
  min_open = true;
  return *this;
}
Param& Param::at_least(double v) {
  min = v;
  min_open = false;
  return *this;
}
Param& Param::below(double v) {
  max = v;
  max_open = true;
  return *this;
}
Param& Param::at_most(double v) {
  max = v;
  max_open = false;
  return *this;
}

bool Param::in_range(double v) const {
  if (!std::isfinite(v)) return false; // no key takes an infinite value
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Param::range_text() const {
  if (std::isinf(min) && std::isinf(max)) return "";
  std::ostringstream s;
  s.precision(15); // whole numbers up to 2^31 in full
  s << (min_open || std::isinf(min) ? "(" : "[");
  if (std::isinf(min))
    s << "-inf";
  else
    s << min;
  s << ", ";
  if (std::isinf(max))
    s << "inf";
  else
    s << max;
  s << (max_open || std::isinf(max) ? ")" : "]");
  return s.str();
}

const Param* Schema::find(const std::string& key) const {
  for (const Param& p : params)
    if (p.key == key) return &p;
  return nullptr;
}

} // namespace hf
