#include "hf/replace_file.hpp"

#include "hf/errors.hpp"

#include <cstdio>
#include <fstream>

namespace hf {

void replace_file(const std::string& path, const std::string& text, const std::string& what) {
  const std::string tmp = path + ".tmp";
  std::ofstream out(tmp);
  out << text;
  // A full disk may show only when the last bytes go out, at the close: checked after it, so a
  // cut file never replaces a whole one.
  out.close();
  if (!out) {
    std::remove(tmp.c_str());
    throw RunError(path + ": cannot write the " + what + " (disk full, or the folder gone?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw RunError(path + ": cannot replace the " + what);
  }
}

} // namespace hf
