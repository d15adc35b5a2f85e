#include "hf/series_csv.hpp"

#include "hf/errors.hpp"

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace hf {

SeriesCsv::SeriesCsv(const std::string& path)
    : path_(path), fd_(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)) {
  if (fd_ < 0)
    throw RunError(path + ": cannot create the time series (" + std::strerror(errno) + ")");
}

SeriesCsv::~SeriesCsv() {
  ::close(fd_);
}

void SeriesCsv::add(const char* format, ...) {
  char piece[256];
  std::va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(piece, sizeof piece, format, args);
  va_end(args);
  if (n < 0) throw RunError(path_ + ": cannot format a row of the time series");
  if (std::size_t(n) < sizeof piece) {
    row_.append(piece, std::size_t(n));
    return;
  }
  // Longer than the piece: formatted again into the row itself.
  const std::size_t at = row_.size();
  row_.resize(at + std::size_t(n) + 1);
  va_start(args, format);
  std::vsnprintf(&row_[at], std::size_t(n) + 1, format, args);
  va_end(args);
  row_.resize(at + std::size_t(n));
}

void SeriesCsv::end_row() {
  row_ += '\n';
  std::size_t done = 0;
  while (done < row_.size()) {
    const ssize_t n = ::write(fd_, row_.data() + done, row_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      row_.clear();
      // What went out of this row is taken back, so the file ends with its last whole row.
      const bool cut = ::ftruncate(fd_, size_) == 0 && ::lseek(fd_, size_, SEEK_SET) == size_;
      throw RunError(path_ + ": cannot write the time series (" + std::strerror(error) + ")" +
                     (cut ? ": it ends at its last whole row" : ", and its last row may be cut"));
    }
    done += std::size_t(n);
  }
  size_ += off_t(row_.size());
  row_.clear();
}

} // namespace hf
