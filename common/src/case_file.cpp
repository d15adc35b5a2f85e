#include "hf/case_file.hpp"
#include "hf/errors.hpp"
#include "hf/utf8.hpp"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace hf {
namespace {

const char* type_text(ParamType t) {
  switch (t) {
  case ParamType::Real:
    return "a number";
  case ParamType::Integer:
    return "an integer";
  case ParamType::Text:
    return "a string";
  case ParamType::Boolean:
    return "true or false";
  case ParamType::RealList:
    return "a list of numbers";
  }
  return "?";
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

// Text from the user as a message shows it: whole up to 80 characters, else its start and its
// length, so that a mistyped megabyte does not come back twice.
std::string excerpt(const std::string& text) {
  if (text.size() <= 80) return text;
  std::size_t cut = 60;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut; // whole UTF-8
  return text.substr(0, cut) + "... (" + std::to_string(text.size()) + " characters)";
}

// The parser's message quotes the source line; each of its lines as excerpt() shows it.
std::string excerpt_lines(const std::string& text) {
  std::string out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    out += (start > 0 ? "\n" : "") + excerpt(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

std::string location_of(const toml::value& v, const std::string& file) {
  const auto loc = v.location();
  if (loc.file_name().rfind("--set", 0) == 0) return loc.file_name();
  if (loc.line() == 0 || loc.file_name() == "unknown file") return file;
  return file + ":" + std::to_string(loc.line());
}

// The TOML parser reads arrays and inline tables recursively, so text nested some thousands deep
// overflows its stack; no case nests more than a few levels. Brackets and braces in strings and
// comments do not count.
void check_nesting(const std::string& text, const std::string& name) {
  constexpr int most = 64;
  int depth = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      const std::string close(text.compare(i, 3, std::string(3, c)) == 0 ? 3 : 1, c);
      for (i += close.size(); i < text.size() && text.compare(i, close.size(), close) != 0; ++i)
        if (c == '"' && text[i] == '\\') ++i; // the escaped character may be a quote
      i += close.size() - 1;
    } else if (c == '[' || c == '{') {
      if (++depth > most)
        throw UsageError(name + ": arrays or inline tables nested more than " +
                         std::to_string(most) + " deep");
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
}

// TOML is UTF-8, and the case text goes to the solvers in metadata that must be (PROTOCOL.md
// section 5); the parser itself takes a stray byte in a comment for "an invalid key".
void check_utf8(const std::string& text, const std::string& name) {
  const std::size_t at = invalid_utf8_at(text);
  if (at == std::string::npos) return;
  const std::size_t line_start = text.rfind('\n', at) + 1; // npos + 1 is 0
  const auto line = 1 + std::count(text.begin(), text.begin() + std::ptrdiff_t(at), '\n');
  char byte[8];
  std::snprintf(byte, sizeof byte, "0x%02x", static_cast<unsigned char>(text[at]));
  throw UsageError(name + ":" + std::to_string(line) + ": byte " + byte + " at column " +
                   std::to_string(at - line_start + 1) +
                   " is not UTF-8; a case file is UTF-8 text (convert it, e.g. with iconv)");
}

toml::value parse_text(const std::string& text, const std::string& name) {
  check_utf8(text, name);
  check_nesting(text, name);
  std::istringstream in(text);
  try {
    return toml::parse(in, name);
  } catch (const toml::syntax_error& e) {
    throw UsageError("case " + name + " is not valid TOML:\n" + e.what());
  }
}

// Merges `from` into `into`, tables recursively, other values replaced.
void merge(toml::value& into, const toml::value& from) {
  for (const auto& [k, v] : from.as_table()) {
    auto& t = into.as_table();
    auto it = t.find(k);
    if (it != t.end() && it->second.is_table() && v.is_table())
      merge(it->second, v);
    else
      t[k] = v;
  }
}

void apply_override(toml::value& root, const std::string& spec) {
  if (invalid_utf8_at(spec) != std::string::npos)
    throw UsageError("--set " + excerpt(valid_utf8(spec)) +
                     ": not UTF-8 text (each byte that is not shows as U+FFFD)");
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError("--set " + excerpt(spec) + ": expected section.key=value");
  const std::string key = spec.substr(0, eq), value = spec.substr(eq + 1);
  const std::string name = "--set " + excerpt(spec);
  // On two lines it could set keys of its own choosing besides `key`.
  if (spec.find_first_of("\n\r") != std::string::npos)
    throw UsageError(name + ": a --set must be on one line");
  check_nesting(value, name);
  toml::value parsed;
  std::istringstream in(key + " = " + value);
  try {
    parsed = toml::parse(in, name);
  } catch (const toml::syntax_error&) {
    // A bare word such as trt is meant as text.
    std::ostringstream quoted;
    quoted << key << " = " << std::quoted(value);
    std::istringstream again(quoted.str());
    try {
      parsed = toml::parse(again, name);
    } catch (const toml::syntax_error& e) {
      throw UsageError(name + ": cannot read it as TOML: " + excerpt_lines(e.what()));
    }
  }
  merge(root, parsed);
}

} // namespace

Section::Section(toml::value table, const Schema& schema, std::string file)
    : table_(std::move(table)), schema_(schema), file_(std::move(file)) {
  if (!table_.is_table()) throw UsageError(file_ + ": [" + schema_.name + "] must be a table");
  validate();
}

void Section::validate() const {
  for (const auto& [key, v] : table_.as_table()) {
    const Param* p = schema_.find(key);
    const bool sub =
        std::find(schema_.tables.begin(), schema_.tables.end(), key) != schema_.tables.end();
    const bool arr = std::find(schema_.table_arrays.begin(), schema_.table_arrays.end(), key) !=
                     schema_.table_arrays.end();
    if (sub) {
      if (!v.is_table()) fail(key, "must be a table [" + schema_.name + "." + key + "]");
      continue;
    }
    if (arr) {
      if (!v.is_array())
        fail(key, "must be an array of tables [[" + schema_.name + "." + key + "]]");
      continue;
    }
    if (!p) {
      std::string best;
      std::size_t best_d = 3;
      auto consider = [&](const std::string& k) {
        const std::size_t d = edit_distance(key, k);
        if (d < best_d) best_d = d, best = k;
      };
      for (const Param& q : schema_.params) consider(q.key);
      for (const auto& t : schema_.tables) consider(t);
      for (const auto& t : schema_.table_arrays) consider(t);
      fail(key, "unknown key" + (best.empty() ? std::string() : " (did you mean '" + best + "'?)"));
    }
    const bool ok = (p->type == ParamType::Real && (v.is_floating() || v.is_integer())) ||
                    (p->type == ParamType::Integer && v.is_integer()) ||
                    (p->type == ParamType::Text && v.is_string()) ||
                    (p->type == ParamType::Boolean && v.is_boolean()) ||
                    (p->type == ParamType::RealList && v.is_array());
    if (!ok) fail(key, std::string("must be ") + type_text(p->type));
    if (p->type == ParamType::RealList) {
      for (const auto& e : v.as_array())
        if (!e.is_floating() && !e.is_integer()) fail(key, "must be a list of numbers");
      if (p->list_size && v.as_array().size() != p->list_size)
        fail(key, "must have " + std::to_string(p->list_size) + " numbers");
    }
    if (p->type == ParamType::Real || p->type == ParamType::Integer ||
        p->type == ParamType::RealList) {
      std::vector<double> values;
      if (p->type == ParamType::RealList)
        for (const auto& e : v.as_array())
          values.push_back(e.is_integer() ? double(e.as_integer()) : e.as_floating());
      else
        values.push_back(v.is_integer() ? double(v.as_integer()) : v.as_floating());
      for (double x : values)
        if (!p->in_range(x)) {
          std::ostringstream m;
          m.precision(15);
          m << "= " << x;
          if (Param::representable(x))
            m << " is out of range " << p->range_text();
          else
            m << " must be a finite number within a double's range";
          m << " (" << p->doc << ")";
          fail(key, m.str());
        }
    }
    if (p->type == ParamType::Text && !p->choices.empty()) {
      const std::string s = v.as_string();
      if (std::find(p->choices.begin(), p->choices.end(), s) == p->choices.end()) {
        std::string list;
        for (const auto& c : p->choices) list += (list.empty() ? "" : ", ") + c;
        fail(key, "= \"" + excerpt(s) + "\" is not one of: " + list);
      }
    }
  }
  for (const Param& p : schema_.params)
    if (p.default_value.empty() && !given(p.key))
      throw UsageError(file_ + ": [" + schema_.name + "] missing required key '" + p.key + "' (" +
                       p.doc + (p.unit.empty() || p.unit == "1" ? "" : ", in " + p.unit) + ")");
}

const toml::value* Section::value(const std::string& key) const {
  const auto& t = table_.as_table();
  auto it = t.find(key);
  return it == t.end() ? nullptr : &it->second;
}

bool Section::given(const std::string& key) const {
  return value(key) != nullptr;
}

const Param& Section::param(const std::string& key, ParamType type) const {
  const Param* p = schema_.find(key);
  if (!p || p->type != type)
    throw std::logic_error("[" + schema_.name + "] '" + key +
                           "' is not a schema parameter of that type");
  return *p;
}

namespace {
toml::value default_of(const Param& p, const std::string& section) {
  std::istringstream in("v = " + p.default_value);
  return toml::find(toml::parse(in, "default of " + section + "." + p.key), "v");
}
} // namespace

double Section::real(const std::string& key) const {
  const Param& p = param(key, ParamType::Real);
  const toml::value* v = value(key);
  const toml::value d = v ? *v : default_of(p, schema_.name);
  return d.is_integer() ? double(d.as_integer()) : d.as_floating();
}

std::int64_t Section::integer(const std::string& key) const {
  const Param& p = param(key, ParamType::Integer);
  const toml::value* v = value(key);
  return v ? v->as_integer() : default_of(p, schema_.name).as_integer();
}

std::string Section::text(const std::string& key) const {
  const Param& p = param(key, ParamType::Text);
  const toml::value* v = value(key);
  return v ? v->as_string().str : default_of(p, schema_.name).as_string().str;
}

bool Section::flag(const std::string& key) const {
  const Param& p = param(key, ParamType::Boolean);
  const toml::value* v = value(key);
  return v ? v->as_boolean() : default_of(p, schema_.name).as_boolean();
}

std::vector<double> Section::reals(const std::string& key) const {
  const Param& p = param(key, ParamType::RealList);
  const toml::value* v = value(key);
  const toml::value d = v ? *v : default_of(p, schema_.name);
  std::vector<double> out;
  for (const auto& e : d.as_array())
    out.push_back(e.is_integer() ? double(e.as_integer()) : e.as_floating());
  return out;
}

bool Section::has_table(const std::string& name) const {
  const toml::value* v = value(name);
  return v && v->is_table();
}

Section Section::table(const std::string& name, const Schema& schema) const {
  const toml::value* v = value(name);
  return Section(v ? *v : toml::value(toml::table{}), schema, file_);
}

std::vector<Section> Section::table_array(const std::string& name, const Schema& schema) const {
  std::vector<Section> out;
  const toml::value* v = value(name);
  if (!v) return out;
  for (const auto& e : v->as_array()) {
    if (!e.is_table())
      fail(name, "must be an array of tables [[" + schema_.name + "." + name + "]]");
    out.emplace_back(e, schema, file_);
  }
  return out;
}

std::string Section::where(const std::string& key) const {
  const toml::value* v = value(key);
  return v ? location_of(*v, file_) : file_;
}

void Section::fail(const std::string& key, const std::string& message) const {
  throw UsageError(where(key) + ": [" + schema_.name + "] " + excerpt(key) + " " + message);
}

CaseFile CaseFile::load(const std::string& path, const std::vector<std::string>& overrides) {
  // A folder opens as an empty stream, which would read as a case with every key missing.
  if (std::filesystem::is_directory(path))
    throw UsageError(path + ": is a folder, not a case file");
  std::ifstream in(path);
  if (!in) throw UsageError(path + ": cannot open the case file");
  std::stringstream buf;
  buf << in.rdbuf();
  return from_text(buf.str(), path, overrides);
}

CaseFile CaseFile::from_text(const std::string& text, const std::string& name,
                             const std::vector<std::string>& overrides) {
  CaseFile c;
  c.text_ = text;
  c.name_ = name;
  c.overrides_ = overrides;
  c.root_ = parse_text(text, name);
  for (const auto& o : overrides) apply_override(c.root_, o);
  return c;
}

void CaseFile::allow_sections(const std::vector<std::string>& allowed) const {
  for (const auto& [k, v] : root_.as_table()) {
    const bool known = std::find(allowed.begin(), allowed.end(), k) != allowed.end();
    if (known && !v.is_table())
      throw UsageError(location_of(v, name_) + ": '" + excerpt(k) + "' must be a section, [" +
                       excerpt(k) + "], not a value");
    if (!known) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "[" : ", [") + a + "]";
      throw UsageError(location_of(v, name_) + ": unknown section or top-level key '" + excerpt(k) +
                       "' (allowed: " + list + ")");
    }
  }
}

bool CaseFile::has_section(const std::string& name) const {
  const auto& t = root_.as_table();
  return t.count(name) != 0;
}

Section CaseFile::section(const std::string& name, const Schema& schema) const {
  const auto& t = root_.as_table();
  auto it = t.find(name);
  return Section(it == t.end() ? toml::value(toml::table{}) : it->second, schema, name_);
}

std::string CaseFile::text() const {
  std::string out = text_;
  for (const auto& o : overrides_) out += "\n# --set " + o;
  return out;
}

} // namespace hf
