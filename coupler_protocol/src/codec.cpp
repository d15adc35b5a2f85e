#include "hf/cp/codec.hpp"
#include "hf/cp/frame_pool.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/utf8.hpp"
#include <limits>

// Arrays travel as the host's bytes; the protocol is little-endian.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "HFCP needs a little-endian host");

namespace hf::cp {
namespace {

template <class T> void put(unsigned char* p, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}

template <class T> T get(const unsigned char* p) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(p[i]) << (8 * i);
  return v;
}

const unsigned char kMagic[4] = {'H', 'F', 'C', 'P'};

bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > kMaxNameLength) return false;
  for (char c : n)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

bool valid_key(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.')) return false;
  return true;
}

} // namespace

std::string encode_meta(const std::map<std::string, std::string>& meta) {
  std::string out;
  for (const auto& [key, value] : meta) {
    if (!valid_key(key))
      throw std::invalid_argument("metadata key '" + key + "' is not [a-z0-9_.]+");
    if (invalid_utf8_at(value) != std::string::npos)
      throw std::invalid_argument("metadata value of '" + key + "' is not UTF-8");
    out += key;
    out += '=';
    for (char c : value) {
      if (c == '\\')
        out += "\\\\";
      else if (c == '\n')
        out += "\\n";
      else
        out += c;
    }
    out += '\n';
  }
  return out;
}

std::map<std::string, std::string> decode_meta(const std::string& text) {
  std::map<std::string, std::string> meta;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t eq = line.find('=');
    const std::string where = "metadata line " + std::to_string(line_no);
    if (eq == std::string::npos) throw ProtocolError(where + " has no '='");
    const std::string key = line.substr(0, eq);
    if (!valid_key(key)) throw ProtocolError(where + ": key '" + key + "' is not [a-z0-9_.]+");
    std::string value;
    for (std::size_t i = eq + 1; i < line.size(); ++i) {
      if (line[i] != '\\') {
        value += line[i];
        continue;
      }
      if (i + 1 == line.size()) throw ProtocolError(where + ": value ends in a lone backslash");
      const char e = line[++i];
      if (e == 'n')
        value += '\n';
      else if (e == '\\')
        value += '\\';
      else
        throw ProtocolError(where + ": unknown escape '\\" + std::string(1, e) + "'");
    }
    if (const std::size_t bad = invalid_utf8_at(value); bad != std::string::npos)
      throw ProtocolError(where + ": the value of '" + key + "' is not UTF-8 (byte " +
                          std::to_string(bad + 1) + ")");
    if (!meta.emplace(key, value).second)
      throw ProtocolError(where + ": key '" + key + "' repeated");
  }
  return meta;
}

namespace {

// Header, manifest and metadata frames.
std::vector<zmq::message_t> encode_head(const Message& m) {
  for (const Array& a : m.arrays)
    if (!valid_name(a.name))
      throw std::invalid_argument("array name '" + a.name + "' is not [a-z0-9_]{1,24}");
  const std::string meta = encode_meta(m.meta);
  std::vector<zmq::message_t> frames;
  frames.reserve(3 + m.arrays.size());

  zmq::message_t header(kHeaderSize);
  auto* h = static_cast<unsigned char*>(header.data());
  std::memcpy(h, kMagic, 4);
  put<std::uint16_t>(h + 4, m.major);
  put<std::uint16_t>(h + 6, m.minor);
  put<std::uint16_t>(h + 8, static_cast<std::uint16_t>(m.type));
  put<std::uint16_t>(h + 10, m.flags);
  put<std::uint32_t>(h + 12, kHeaderSize);
  put<std::uint64_t>(h + 16, m.window);
  put<std::uint64_t>(h + 24, m.item_count);
  put<std::uint32_t>(h + 32, static_cast<std::uint32_t>(3 + m.arrays.size()));
  put<std::uint32_t>(h + 36, 0);
  put<std::uint64_t>(h + 40, meta.size());
  frames.push_back(std::move(header));

  zmq::message_t manifest(kManifestEntrySize * m.arrays.size());
  auto* e = static_cast<unsigned char*>(manifest.data());
  if (!m.arrays.empty()) std::memset(e, 0, manifest.size());
  for (const Array& a : m.arrays) {
    std::memcpy(e, a.name.data(), a.name.size());
    e[24] = static_cast<unsigned char>(a.dtype);
    e[25] = a.components;
    e += kManifestEntrySize;
  }
  frames.push_back(std::move(manifest));
  frames.emplace_back(meta.data(), meta.size());
  return frames;
}

} // namespace

std::vector<zmq::message_t> encode(const Message& m) {
  auto frames = encode_head(m);
  for (const Array& a : m.arrays) frames.push_back(pooled_frame(a.bytes(), a.size()));
  return frames;
}

std::vector<zmq::message_t> encode(Message&& m) {
  auto frames = encode_head(m);
  for (Array& a : m.arrays) frames.push_back(std::move(a.data));
  return frames;
}

Message decode(std::vector<zmq::message_t>& frames, const std::string& peer,
               std::size_t max_frame_bytes) {
  const std::string from = "message from " + peer;
  if (frames.empty()) throw ProtocolError(from + ": no frames");
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].size() > max_frame_bytes)
      throw ProtocolError(from + ": frame " + std::to_string(i) + " is oversized (" +
                          std::to_string(frames[i].size()) + " bytes, limit " +
                          std::to_string(max_frame_bytes) + ")");

  const zmq::message_t& header = frames[0];
  if (header.size() < kHeaderSize)
    throw ProtocolError(from + ": header is " + std::to_string(header.size()) +
                        " bytes, shorter than the " + std::to_string(kHeaderSize) + " of HFCP " +
                        std::to_string(kMajor) + ".x");
  const auto* h = static_cast<const unsigned char*>(header.data());
  if (std::memcmp(h, kMagic, 4) != 0)
    throw ProtocolError(from + ": wrong magic (not an HFCP message)");
  const auto header_size = get<std::uint32_t>(h + 12);
  if (header_size < kHeaderSize || header.size() < header_size)
    throw ProtocolError(from + ": header is " + std::to_string(header.size()) +
                        " bytes but declares header_size " + std::to_string(header_size));

  Message m;
  m.major = get<std::uint16_t>(h + 4);
  m.minor = get<std::uint16_t>(h + 6);
  const auto type = get<std::uint16_t>(h + 8);
  if (m.major != kMajor)
    throw VersionError(from + ": protocol version " + std::to_string(m.major) + "." +
                       std::to_string(m.minor) + " is not compatible with ours, " +
                       std::to_string(kMajor) + "." + std::to_string(kMinor) +
                       " (majors differ); run solvers built from the same protocol major");
  if (!is_known_type(type))
    throw ProtocolError(from + ": unknown message type " + std::to_string(type));
  m.type = static_cast<MessageType>(type);
  m.flags = get<std::uint16_t>(h + 10);
  m.window = get<std::uint64_t>(h + 16);
  m.item_count = get<std::uint64_t>(h + 24);
  const auto frame_count = get<std::uint32_t>(h + 32);
  const auto meta_size = get<std::uint64_t>(h + 40);
  const std::string what = from + ", " + m.label();

  if (frame_count < 3 || frame_count != frames.size())
    throw ProtocolError(what + ": header declares " + std::to_string(frame_count) +
                        " frames, received " + std::to_string(frames.size()));
  const std::size_t n_arrays = frame_count - 3;
  if (frames[1].size() != kManifestEntrySize * n_arrays)
    throw ProtocolError(what + ": manifest frame is " + std::to_string(frames[1].size()) +
                        " bytes, " + std::to_string(n_arrays) + " arrays need " +
                        std::to_string(kManifestEntrySize * n_arrays));
  if (frames[2].size() != meta_size)
    throw ProtocolError(what + ": metadata frame is " + std::to_string(frames[2].size()) +
                        " bytes, header declares " + std::to_string(meta_size));
  try {
    m.meta = decode_meta(frames[2].to_string());
  } catch (const ProtocolError& e) {
    throw ProtocolError(what + ": " + e.what());
  }

  const auto* e = static_cast<const unsigned char*>(frames[1].data());
  m.arrays.resize(n_arrays);
  for (std::size_t j = 0; j < n_arrays; ++j, e += kManifestEntrySize) {
    Array& a = m.arrays[j];
    std::size_t len = 0;
    while (len < kMaxNameLength && e[len] != 0) ++len;
    a.name.assign(reinterpret_cast<const char*>(e), len);
    const std::string arr = what + ": array " + std::to_string(j) + " '" + a.name + "'";
    if (!valid_name(a.name)) throw ProtocolError(arr + ": name is not [a-z0-9_]{1,24}");
    for (std::size_t k = 0; k < j; ++k)
      if (m.arrays[k].name == a.name) throw ProtocolError(arr + ": name repeated");
    if (!is_known_dtype(e[24]))
      throw ProtocolError(arr + ": unknown dtype " + std::to_string(e[24]));
    a.dtype = static_cast<DType>(e[24]);
    a.components = e[25];
    if (a.components < 1 || a.components > 16)
      throw ProtocolError(arr + ": " + std::to_string(a.components) +
                          " components, allowed 1 to 16");
    const std::size_t row = a.components * dtype_size(a.dtype);
    if (m.item_count > std::numeric_limits<std::size_t>::max() / row)
      throw ProtocolError(arr + ": item_count " + std::to_string(m.item_count) + " overflows");
    const std::size_t expected = m.item_count * row;
    zmq::message_t& f = frames[3 + j];
    if (f.size() != expected)
      throw ProtocolError(arr + ": frame is " + std::to_string(f.size()) + " bytes, item_count " +
                          std::to_string(m.item_count) + " x " + std::to_string(a.components) +
                          " x " + dtype_name(a.dtype) + " needs " + std::to_string(expected));
    a.data = std::move(f);
  }
  return m;
}

} // namespace hf::cp
