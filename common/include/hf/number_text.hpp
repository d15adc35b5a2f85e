// A number in a message: six significant digits (or `digits`, 17 to tell apart any two doubles),
// in exponent form when it is large or small (std::to_string's fixed form printed 1e300 as 301
// digits and 1e-9 as 0.000000).
#pragma once
#include <cstdio>
#include <string>

namespace hf {

inline std::string number_text(double v, int digits = 6) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

} // namespace hf
