// Encoding a Message into frames and decoding frames into a Message, every size checked first.
#pragma once
#include "hf/cp/message.hpp"
#include <string>
#include <vector>
#include <zmq.hpp>

namespace hf::cp {

// Copies the arrays into the frames; the overload for a temporary moves them instead.
std::vector<zmq::message_t> encode(const Message& message);
std::vector<zmq::message_t> encode(Message&& message);

// Decodes the frames of one message received from `peer` (named in every error).
// Throws VersionError for another major version and ProtocolError for any other defect.
Message decode(std::vector<zmq::message_t>& frames, const std::string& peer,
               std::size_t max_frame_bytes = kMaxFrameBytes);

// The metadata text of PROTOCOL.md section 5.
std::string encode_meta(const std::map<std::string, std::string>& meta);
std::map<std::string, std::string> decode_meta(const std::string& text);

} // namespace hf::cp
