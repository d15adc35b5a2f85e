// A time series as CSV (lbm_series.csv, dem_series.csv, series.csv), written a whole row at a
// time: each row goes to the file in one write as soon as it ends, with no buffer between, so
// whatever ends the run (an interrupt, a kill, a full disk) leaves the file in whole rows.
#pragma once
#include <string>
#include <sys/types.h>

namespace hf {

class SeriesCsv {
public:
  // Creates `path` empty; RunError if it cannot.
  explicit SeriesCsv(const std::string& path);
  ~SeriesCsv();
  SeriesCsv(const SeriesCsv&) = delete;
  SeriesCsv& operator=(const SeriesCsv&) = delete;

  // Appends printf-style text to the row being built.
  void add(const char* format, ...) __attribute__((format(printf, 2, 3)));
  // Writes the row built so far and a line end. A write the disk does not take in full is cut
  // back to the rows before it, and RunError names the file.
  void end_row();

private:
  std::string path_, row_;
  int fd_ = -1;
  off_t size_ = 0; // bytes of whole rows in the file
};

} // namespace hf
