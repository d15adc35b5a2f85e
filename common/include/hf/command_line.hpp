// The command line every executable shares (the README, Running): --help, --version, --keys,
// --check, --set section.key=value, and --connect for a coupled participant; and the mapping of
// errors to exit codes (0 done, 1 run-time failure, 2 bad usage or bad case).
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace hf {

struct CommandLineSpec {
  std::string program;     // "lbm_solver"
  std::string usage;       // "CASE.toml [--set key=value] [--check] | --connect ENDPOINT"
  std::string description; // one paragraph for --help
  bool allow_connect = false;
  bool allow_attach = false;
  std::vector<std::string>
      subcommands; // e.g. {"pack"}: the first word, taking the rest as arguments
  // The reference of the case keys the program reads, which --keys prints (keys_markdown).
  std::function<std::string()> keys;
};

struct CommandLine {
  std::string subcommand; // empty, or one of spec.subcommands
  std::vector<std::string> positional;
  std::vector<std::string> overrides; // from --set
  bool check = false;
  bool attach = false;
  std::string connect;              // endpoint, when coupled
  std::vector<std::string> options; // the remaining --name=value of a subcommand
};

// Parses argv; --help and --version print and exit 0; bad usage throws UsageError.
CommandLine parse_command_line(int argc, char** argv, const CommandLineSpec& spec);

// "0.1.0 (git abc1234)".
std::string version_text();

// Runs `body` and turns its exceptions into a message on stderr and the exit code.
int run_main(const std::string& program, const std::function<int()>& body);

} // namespace hf
