#include "console.hpp"
#include <mutex>

namespace hf::orch {

void print_lines(std::ostream& out, const std::string& text) {
  static std::mutex console;
  std::lock_guard<std::mutex> lock(console);
  out << text;
  if (!text.empty() && text.back() != '\n') out << '\n';
  out.flush();
}

} // namespace hf::orch
