#include "hf/memory_limit.hpp"

#include <cstdio>

#include <unistd.h>

namespace hf {

double physical_memory_bytes() {
  return double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
}

std::string memory_shortfall(double bytes) {
  const double have = physical_memory_bytes();
  if (!(bytes > have) || !(have > 0)) return "";
  char text[128];
  std::snprintf(text, sizeof text, "%.3g GB, more than this machine's %.3g GB of memory",
                bytes * 1e-9, have * 1e-9);
  return text;
}

} // namespace hf
