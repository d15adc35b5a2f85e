// The parameter schema of a case section: each parameter's name, type, unit, default, range and
// one-line doc drive parsing, validation, --check, --keys and the error messages.
#pragma once
#include <limits>
#include <string>
#include <vector>

namespace hf {

enum class ParamType { Real, Integer, Text, Boolean, RealList };

struct Param {
  std::string key;
  ParamType type = ParamType::Real;
  std::string unit; // "1" for dimensionless
  std::string doc;
  std::string default_value; // a TOML literal; empty means required
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  std::vector<std::string> choices; // allowed values of a Text parameter
  std::size_t list_size = 0;        // exact length of a RealList, 0 for any

  static Param real(std::string key, std::string unit, std::string doc);
  static Param integer(std::string key, std::string doc);
  static Param text(std::string key, std::string doc, std::vector<std::string> choices = {});
  static Param boolean(std::string key, std::string doc);
  static Param reals(std::string key, std::string unit, std::string doc, std::size_t size = 0);

  Param& def(std::string toml_literal);
  Param& above(double v);    // > v
  Param& at_least(double v); // >= v
  Param& below(double v);    // < v
  Param& at_most(double v);  // <= v
  // "(0.5, inf)", "[0, 1]" or "" for an unbounded parameter.
  std::string range_text() const;
  bool in_range(double v) const;
  // Finite and short of the largest double, which is what the TOML reader makes of a literal past
  // a double's range (1e999): no key takes either.
  static bool representable(double v);
};

struct Schema {
  std::string name; // the table's path, e.g. "lbm" or "lbm.injection"
  std::vector<Param> params;
  std::vector<std::string> tables;       // sub-tables it may hold
  std::vector<std::string> table_arrays; // arrays of tables it may hold
  const Param* find(const std::string& key) const;
};

// The reference of a program's case keys, for --keys: one Markdown table per section, in the
// order given, each headed [name] (or [[name]] where the section before it of the parent's name
// lists it among its arrays of tables), with each key's type, default, unit, allowed values and
// meaning.
std::string keys_markdown(const std::vector<Schema>& sections);

} // namespace hf
