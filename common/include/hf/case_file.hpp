// A case: one TOML file with [dem], [lbm], [coupling] and [output] sections (cases/KEYS.md),
// with --set overrides. Sections are read through their Schema: every unknown key, wrong type or
// out-of-range value is refused with the file, line and reason (hf::UsageError).
#pragma once
#include "hf/schema.hpp"
#include <cstdint>
#include <string>
#include <toml.hpp>
#include <vector>

namespace hf {

class Section {
public:
  Section(toml::value table, const Schema& schema, std::string file);

  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  std::string text(const std::string& key) const;
  bool flag(const std::string& key) const;
  std::vector<double> reals(const std::string& key) const;
  // Whether the case gives `key` itself (rather than falling back to the default).
  bool given(const std::string& key) const;

  bool has_table(const std::string& name) const;
  // The sub-table `name` (empty, so all defaults, when absent).
  Section table(const std::string& name, const Schema& schema) const;
  std::vector<Section> table_array(const std::string& name, const Schema& schema) const;

  // "case.toml:12" for a key given in the file, "--set lbm.tau=0.9" for an override.
  std::string where(const std::string& key) const;
  // Throws UsageError "WHERE: [section] key: message".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  const std::string& name() const { return schema_.name; }

private:
  const Param& param(const std::string& key, ParamType type) const;
  const toml::value* value(const std::string& key) const;
  void validate() const;

  toml::value table_;
  Schema schema_;
  std::string file_;
};

class CaseFile {
public:
  // Reads `path`; `overrides` are "section.key=value" (value in TOML, bare words taken as text).
  static CaseFile load(const std::string& path, const std::vector<std::string>& overrides = {});
  // The same from text already in memory (a case received over the protocol).
  static CaseFile from_text(const std::string& text, const std::string& name,
                            const std::vector<std::string>& overrides = {});

  // Refuses top-level sections other than `allowed`.
  void allow_sections(const std::vector<std::string>& allowed) const;
  Section section(const std::string& name, const Schema& schema) const;
  bool has_section(const std::string& name) const;
  // The case text with the overrides appended as comments, for output files.
  std::string text() const;
  const std::string& name() const { return name_; }
  // The file's own text and the overrides, to hand the same case to another process.
  const std::string& source_text() const { return text_; }
  const std::vector<std::string>& overrides() const { return overrides_; }

private:
  toml::value root_;
  std::string text_;
  std::string name_;
  std::vector<std::string> overrides_;
};

} // namespace hf
