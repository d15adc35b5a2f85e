// A benchmark's whole-number option, shared by the benchmarks' command lines.
#pragma once
#include <cstdio>
#include <cstdlib>

namespace hf::bench {

// The whole number `text` given to `option` of `program`, from `least` to 2^20; anything else
// is a usage error: a message naming the option and exit code 2.
inline int count_argument(const char* program, const char* option, const char* text, int least) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < least || v > 1 << 20) {
    std::fprintf(stderr, "%s: %s needs a whole number of at least %d, got '%s'\n", program, option,
                 least, text);
    std::exit(2);
  }
  return int(v);
}

} // namespace hf::bench
