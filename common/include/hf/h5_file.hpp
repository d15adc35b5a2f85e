// Writing HDF5 output (BUILD_AND_OUTPUT.md): one file per solver, a group per output step,
// arrays in C order. The file is opened for each output and closed after it, because HDF5 locks a
// file while it is open and a crash must not leave earlier outputs unreadable.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace hf {

class H5File {
public:
  // Creates (truncates) `path`. Throws RunError if it cannot.
  static H5File create(const std::string& path);
  // Opens an existing file for appending.
  static H5File append(const std::string& path);
  H5File(H5File&& other) noexcept;
  H5File& operator=(H5File&&) = delete;
  H5File(const H5File&) = delete;
  ~H5File();

  // Datasets; `dims` in C order, intermediate groups created as needed.
  void write(const std::string& path, const std::vector<std::size_t>& dims, const double* data);
  void write(const std::string& path, const std::vector<std::size_t>& dims, const float* data);
  void write(const std::string& path, const std::vector<std::size_t>& dims,
             const std::int64_t* data);
  void write(const std::string& path, const std::vector<std::size_t>& dims,
             const std::uint8_t* data);
  // Attributes on a group ("/" for the file); the group is created if needed.
  void attribute(const std::string& group, const std::string& name, double value);
  void attribute(const std::string& group, const std::string& name, std::int64_t value);
  void attribute(const std::string& group, const std::string& name, const std::string& value);
  void close();
  const std::string& path() const { return path_; }

private:
  H5File(std::int64_t id, std::string path) : id_(id), path_(std::move(path)) {}
  std::int64_t group(const std::string& path);
  void write_raw(const std::string& path, const std::vector<std::size_t>& dims, std::int64_t type,
                 const void* data);
  std::int64_t id_ = -1;
  std::string path_;
};

} // namespace hf
