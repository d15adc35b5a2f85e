// A protocol message as it travels: header fields, metadata text and named arrays (PROTOCOL.md
// 2-5).
#pragma once
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>
#include <zmq.hpp>

namespace hf::cp {

constexpr std::uint16_t kMajor = 1;
constexpr std::uint16_t kMinor = 0;
constexpr std::size_t kHeaderSize = 48;
constexpr std::size_t kManifestEntrySize = 32;
constexpr std::size_t kMaxNameLength = 24;
constexpr std::size_t kMaxFrameBytes = std::size_t(256) << 20;

enum class MessageType : std::uint16_t {
  Hello = 1,
  Config = 2,
  Static = 3,
  Step = 4,
  Result = 5,
  Output = 6,
  Checkpoint = 7,
  Finish = 8,
  Error = 9,
};
constexpr std::uint16_t kFlagReply = 1;

// "HELLO", "STEP", ...; "type 42" for a number that is no message type.
std::string type_name(std::uint16_t type);
bool is_known_type(std::uint16_t type);

enum class DType : std::uint8_t { F64 = 1, F32 = 2, I64 = 3, I32 = 4, U64 = 5, U32 = 6, U8 = 7 };
std::size_t dtype_size(DType d);
std::string dtype_name(DType d);
bool is_known_dtype(std::uint8_t d);

template <class T> constexpr DType dtype_of();
template <> constexpr DType dtype_of<double>() {
  return DType::F64;
}
template <> constexpr DType dtype_of<float>() {
  return DType::F32;
}
template <> constexpr DType dtype_of<std::int64_t>() {
  return DType::I64;
}
template <> constexpr DType dtype_of<std::int32_t>() {
  return DType::I32;
}
template <> constexpr DType dtype_of<std::uint64_t>() {
  return DType::U64;
}
template <> constexpr DType dtype_of<std::uint32_t>() {
  return DType::U32;
}
template <> constexpr DType dtype_of<std::uint8_t>() {
  return DType::U8;
}

// One array frame: item_count rows of `components` values, C order, little-endian bytes. The
// bytes live in the ZeroMQ frame itself, so a received array is never copied until it is read.
struct Array {
  std::string name;
  DType dtype = DType::F64;
  std::uint8_t components = 1;
  zmq::message_t data;
  const unsigned char* bytes() const { return static_cast<const unsigned char*>(data.data()); }
  std::size_t size() const { return data.size(); }
};

struct Message {
  MessageType type = MessageType::Error;
  std::uint16_t flags = 0;
  std::uint16_t major = kMajor;
  std::uint16_t minor = kMinor;
  std::uint64_t window = 0;
  std::uint64_t item_count = 0;
  std::map<std::string, std::string> meta;
  std::vector<Array> arrays;

  bool is_reply() const { return (flags & kFlagReply) != 0; }
  // "STEP", "RESULT|REPLY", ... for error messages.
  std::string label() const;

  // Adds an array of item_count rows; throws std::invalid_argument if the length disagrees.
  template <class T>
  void add_array(const std::string& name, int components, const std::vector<T>& values) {
    add_raw(name, dtype_of<T>(), components, values.data(), values.size() * sizeof(T));
  }
  // The named array as values; throws ProtocolError if missing or of another dtype or width.
  template <class T> std::vector<T> array(const std::string& name, int components) const {
    std::vector<T> out;
    array_into(name, components, out);
    return out;
  }
  // The same into `out`, reusing its storage (no allocation in a loop of windows).
  template <class T>
  void array_into(const std::string& name, int components, std::vector<T>& out) const {
    const Array& a = find_array(name, dtype_of<T>(), components);
    out.resize(a.size() / sizeof(T));
    if (!out.empty()) std::memcpy(out.data(), a.bytes(), a.size());
  }
  bool has_array(const std::string& name) const;
  // The bytes of all its arrays: what the message costs on the wire, less header and metadata.
  std::size_t array_bytes() const;
  const Array& find_array(const std::string& name, DType dtype, int components) const;

  // Metadata access; the getters throw ProtocolError naming the key when it is missing or
  // malformed.
  void set(const std::string& key, const std::string& value) { meta[key] = value; }
  void set(const std::string& key, double value);
  void set(const std::string& key, std::int64_t value);
  const std::string& text(const std::string& key) const;
  double number(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;

private:
  void add_raw(const std::string& name, DType dtype, int components, const void* data,
               std::size_t bytes);
};

// A message with no arrays; a reply if `reply`.
Message make_message(MessageType type, bool reply = false, std::uint64_t window = 0);
// An ERROR message carrying `reason`.
Message make_error(const std::string& reason);

} // namespace hf::cp
