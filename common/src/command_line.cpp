#include "hf/command_line.hpp"
#include "hf/endpoint_syntax.hpp"
#include "hf/errors.hpp"
#include "hf/utf8.hpp"
#include "hf/version.hpp"
#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <new>

namespace hf {

std::string version_text() {
  return std::string(HF_VERSION) + " (git " + HF_GIT_HASH + ")";
}

CommandLine parse_command_line(int argc, char** argv, const CommandLineSpec& spec) {
  CommandLine cl;
  std::vector<std::string> args(argv + 1, argv + argc);
  auto usage_error = [&](const std::string& what) {
    throw UsageError(what + "\nusage: " + spec.program + " " + spec.usage + "\n(" + spec.program +
                     " --help for more)");
  };
  std::size_t i = 0;
  if (!args.empty() && std::find(spec.subcommands.begin(), spec.subcommands.end(), args[0]) !=
                           spec.subcommands.end()) {
    cl.subcommand = args[0];
    i = 1;
  }
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const std::string& flag) -> std::string {
      if (i + 1 >= args.size()) usage_error(flag + " needs a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout
          << "usage: " << spec.program << " " << spec.usage << "\n\n"
          << spec.description << "\n\noptions:\n"
          << "  --set SECTION.KEY=VALUE  override a case value (repeatable)\n"
          << "  --check                  read and validate the case, print the derived quantities, "
             "exit\n"
          << (spec.allow_connect
                  ? "  --connect ENDPOINT       run as a coupled participant (ipc:// or tcp://)\n"
                  : "")
          << (spec.allow_attach ? "  --attach                 wait for solvers started elsewhere "
                                  "instead of launching them\n"
                                : "")
          << (spec.keys ? "  --keys                   print every case key it reads, as Markdown "
                          "(type, default, unit,\n                           allowed values, "
                          "meaning), exit\n"
                        : "")
          << "  --version                print the version\n  --help                   this text\n"
          << "\nexit codes: 0 done, 1 run-time failure, 2 bad usage or bad case\n";
      std::exit(0);
    } else if (a == "--keys" && spec.keys) {
      std::cout << spec.keys();
      std::exit(0);
    } else if (a == "--version") {
      std::cout << spec.program << " " << version_text() << "\n";
      std::exit(0);
    } else if (a == "--set") {
      cl.overrides.push_back(value("--set"));
    } else if (a.rfind("--set=", 0) == 0) {
      cl.overrides.push_back(a.substr(6));
    } else if (a == "--check") {
      cl.check = true;
    } else if (a == "--connect" && spec.allow_connect) {
      if (!cl.connect.empty()) usage_error("--connect given twice");
      cl.connect = value("--connect");
      if (cl.connect.empty()) usage_error("--connect needs an endpoint, not an empty word");
      const std::string fault = endpoint_fault(cl.connect, false);
      if (!fault.empty()) usage_error("--connect " + cl.connect + ": " + fault);
    } else if (a == "--attach" && spec.allow_attach) {
      cl.attach = true;
    } else if (!cl.subcommand.empty() && a.rfind("--", 0) == 0) {
      cl.options.push_back(a.find('=') == std::string::npos ? a.substr(2) + "=" + value(a)
                                                            : a.substr(2));
    } else if (a.rfind("-", 0) == 0) {
      usage_error("unknown option " + a);
    } else {
      cl.positional.push_back(a);
    }
  }
  if (cl.subcommand.empty() && cl.connect.empty() && cl.positional.size() != 1)
    usage_error(cl.positional.empty() ? "no case file given" : "more than one case file given");
  // A participant gets its case, overrides included, from the orchestrator.
  if (!cl.connect.empty() && !cl.positional.empty()) usage_error("--connect takes no case file");
  if (!cl.connect.empty() && (!cl.overrides.empty() || cl.check))
    usage_error("--connect takes no --set or --check: a participant gets its case from the "
                "orchestrator; give them to the orchestrator");
  return cl;
}

int run_main(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << program << ": error: " << valid_utf8(e.what()) << "\n";
    return 2;
  } catch (const RunError& e) {
    std::cerr << program << ": run failed: " << valid_utf8(e.what()) << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    // Past the checks made before a run (which count the arrays every run needs), a request the
    // system refuses: a limit set on the process, other programs' memory, or arrays a scene adds.
    std::cerr << program
              << ": run failed: out of memory: the system refused a request for memory (a limit "
                 "on this process, or more than the machine has free); outputs written before "
                 "stay valid\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << program << ": run failed: " << valid_utf8(e.what()) << "\n";
    return 1;
  }
}

} // namespace hf
