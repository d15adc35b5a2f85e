#include "hf/schema.hpp"
#include <cmath>
#include <cstdint>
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

bool Param::representable(double v) {
  return std::isfinite(v) && std::abs(v) < std::numeric_limits<double>::max();
}

bool Param::in_range(double v) const {
  if (!representable(v)) return false;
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

namespace {

std::string type_text(const Param& p) {
  switch (p.type) {
  case ParamType::Real:
    return "real";
  case ParamType::Integer:
    return "integer";
  case ParamType::Text:
    return "text";
  case ParamType::Boolean:
    return "boolean";
  case ParamType::RealList:
    return p.list_size > 0 ? std::to_string(p.list_size) + " reals" : "list of reals";
  }
  return "";
}

// The allowed values in words: the choices of a text, or the range, where the integers' own
// bounds (those of the readers' int) go unsaid.
std::string allowed_text(const Param& p) {
  if (!p.choices.empty()) {
    std::string out;
    for (const std::string& c : p.choices) out += (out.empty() ? "`" : ", `") + c + "`";
    return out;
  }
  const bool integer = p.type == ParamType::Integer;
  const bool low =
      !std::isinf(p.min) && !(integer && p.min <= double(std::numeric_limits<std::int32_t>::min()));
  const bool high =
      !std::isinf(p.max) && !(integer && p.max >= double(std::numeric_limits<std::int32_t>::max()));
  std::ostringstream s;
  s.precision(15);
  if (low && high)
    s << (p.min_open ? "(" : "[") << p.min << ", " << p.max << (p.max_open ? ")" : "]");
  else if (low)
    s << (p.min_open ? "> " : ">= ") << p.min;
  else if (high)
    s << (p.max_open ? "< " : "<= ") << p.max;
  return s.str();
}

// A table cell: a '|' would end it.
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

} // namespace

std::string keys_markdown(const std::vector<Schema>& sections) {
  std::ostringstream out;
  for (const Schema& s : sections) {
    const std::size_t dot = s.name.rfind('.');
    bool array = false;
    if (dot != std::string::npos)
      for (const Schema& parent : sections)
        if (parent.name == s.name.substr(0, dot))
          for (const std::string& a : parent.table_arrays) array |= a == s.name.substr(dot + 1);
    out << "### `" << (array ? "[[" : "[") << s.name << (array ? "]]" : "]") << "`\n\n";
    if (!s.tables.empty() || !s.table_arrays.empty()) {
      out << "Holds";
      std::string sep = " ";
      for (const std::string& t : s.tables) {
        out << sep << "`[" << s.name << "." << t << "]`";
        sep = ", ";
      }
      for (const std::string& t : s.table_arrays) {
        out << sep << "`[[" << s.name << "." << t << "]]`";
        sep = ", ";
      }
      out << ".\n\n";
    }
    out << "| key | type | default | unit | allowed | meaning |\n|---|---|---|---|---|---|\n";
    for (const Param& p : s.params)
      out << "| `" << p.key << "` | " << type_text(p) << " | "
          << (p.default_value.empty() ? "required" : "`" + cell(p.default_value) + "`") << " | "
          << (p.unit == "1" ? "" : cell(p.unit)) << " | " << cell(allowed_text(p)) << " | "
          << cell(p.doc) << " |\n";
    out << "\n";
  }
  return out.str();
}

} // namespace hf
