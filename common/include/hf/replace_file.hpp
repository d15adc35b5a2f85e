// A text file replaced whole (XDMF indexes, the run summary): through a temporary file and a
// rename, so that a reader, or a run that dies, never finds half of it.
#pragma once
#include <string>

namespace hf {

// Writes `text` to `path`. If it cannot be written in full (a full disk, a missing folder) the
// old file stays as it was, the temporary one is removed, and RunError names `what` and the path.
void replace_file(const std::string& path, const std::string& text, const std::string& what);

} // namespace hf
