#include "hf/cp/message.hpp"
#include "hf/cp/frame_pool.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/utf8.hpp"
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace hf::cp {

std::string type_name(std::uint16_t type) {
  switch (static_cast<MessageType>(type)) {
  case MessageType::Hello:
    return "HELLO";
  case MessageType::Config:
    return "CONFIG";
  case MessageType::Static:
    return "STATIC";
  case MessageType::Step:
    return "STEP";
  case MessageType::Result:
    return "RESULT";
  case MessageType::Output:
    return "OUTPUT";
  case MessageType::Checkpoint:
    return "CHECKPOINT";
  case MessageType::Finish:
    return "FINISH";
  case MessageType::Error:
    return "ERROR";
  }
  return "type " + std::to_string(type);
}

bool is_known_type(std::uint16_t type) {
  return type >= 1 && type <= 9;
}

std::size_t dtype_size(DType d) {
  switch (d) {
  case DType::F64:
  case DType::I64:
  case DType::U64:
    return 8;
  case DType::F32:
  case DType::I32:
  case DType::U32:
    return 4;
  case DType::U8:
    return 1;
  }
  return 0;
}

std::string dtype_name(DType d) {
  switch (d) {
  case DType::F64:
    return "f64";
  case DType::F32:
    return "f32";
  case DType::I64:
    return "i64";
  case DType::I32:
    return "i32";
  case DType::U64:
    return "u64";
  case DType::U32:
    return "u32";
  case DType::U8:
    return "u8";
  }
  return "dtype " + std::to_string(int(d));
}

bool is_known_dtype(std::uint8_t d) {
  return d >= 1 && d <= 7;
}

std::size_t Message::array_bytes() const {
  std::size_t bytes = 0;
  for (const Array& a : arrays) bytes += a.size();
  return bytes;
}

std::string Message::label() const {
  return type_name(static_cast<std::uint16_t>(type)) + (is_reply() ? "|REPLY" : "");
}

void Message::add_raw(const std::string& name, DType dtype, int components, const void* data,
                      std::size_t bytes) {
  if (name.empty() || name.size() > kMaxNameLength)
    throw std::invalid_argument("array name '" + name + "' must have 1 to 24 characters");
  if (components < 1 || components > 16)
    throw std::invalid_argument("array '" + name + "' must have 1 to 16 components");
  if (has_array(name)) throw std::invalid_argument("array '" + name + "' added twice");
  const std::size_t expected = item_count * components * dtype_size(dtype);
  if (bytes != expected)
    throw std::invalid_argument("array '" + name + "' has " + std::to_string(bytes) +
                                " bytes, item_count " + std::to_string(item_count) + " x " +
                                std::to_string(components) + " x " + dtype_name(dtype) + " needs " +
                                std::to_string(expected));
  Array a;
  a.name = name;
  a.dtype = dtype;
  a.components = static_cast<std::uint8_t>(components);
  a.data = pooled_frame(data, bytes);
  arrays.push_back(std::move(a));
}

bool Message::has_array(const std::string& name) const {
  for (const Array& a : arrays)
    if (a.name == name) return true;
  return false;
}

const Array& Message::find_array(const std::string& name, DType dtype, int components) const {
  for (const Array& a : arrays) {
    if (a.name != name) continue;
    if (a.dtype != dtype || a.components != components)
      throw ProtocolError(label() + ": array '" + name + "' is " + dtype_name(a.dtype) + " x" +
                          std::to_string(a.components) + ", expected " + dtype_name(dtype) + " x" +
                          std::to_string(components));
    return a;
  }
  throw ProtocolError(label() + ": required array '" + name + "' is missing");
}

void Message::set(const std::string& key, double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  meta[key] = buf;
}

void Message::set(const std::string& key, std::int64_t value) {
  meta[key] = std::to_string(value);
}

const std::string& Message::text(const std::string& key) const {
  auto it = meta.find(key);
  if (it == meta.end()) throw ProtocolError(label() + ": required key '" + key + "' is missing");
  return it->second;
}

namespace {
// PROTOCOL.md section 5: a number as %.17g writes it (digits, an optional fraction and exponent,
// or nan), an integer as digits; no space and no other form (strtod alone took " 5", hex and
// "infinity").
bool decimal_text(const std::string& s, bool integer) {
  auto digit = [&](std::size_t i) { return i < s.size() && s[i] >= '0' && s[i] <= '9'; };
  std::size_t i = !s.empty() && (s[0] == '+' || s[0] == '-') ? 1 : 0;
  if (!integer && s.compare(i, std::string::npos, "nan") == 0) return true;
  std::size_t digits = 0;
  for (; digit(i); ++i) ++digits;
  if (!integer && i < s.size() && s[i] == '.')
    for (++i; digit(i); ++i) ++digits;
  if (digits == 0) return false;
  if (!integer && i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (!digit(i)) return false;
    while (digit(i)) ++i;
  }
  return i == s.size();
}
} // namespace

double Message::number(const std::string& key) const {
  const std::string& s = text(key);
  if (!decimal_text(s, false))
    throw ProtocolError(label() + ": key '" + key + "' = '" + s + "' is not a number");
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  // Only overflow is refused: strtod also flags subnormals, which %.17g writes and must read back.
  if (s.empty() || *end != '\0' || std::abs(v) == HUGE_VAL)
    throw ProtocolError(label() + ": key '" + key + "' = '" + s + "' is not a number");
  return v;
}

std::int64_t Message::integer(const std::string& key) const {
  const std::string& s = text(key);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (!decimal_text(s, true) || *end != '\0' || errno == ERANGE)
    throw ProtocolError(label() + ": key '" + key + "' = '" + s + "' is not an integer");
  return v;
}

Message make_message(MessageType type, bool reply, std::uint64_t window) {
  Message m;
  m.type = type;
  m.flags = reply ? kFlagReply : 0;
  m.window = window;
  return m;
}

Message make_error(const std::string& reason) {
  Message m = make_message(MessageType::Error);
  // A reason may quote the case or a peer's text, whatever its bytes; metadata is UTF-8.
  m.set("reason", valid_utf8(reason));
  return m;
}

} // namespace hf::cp
