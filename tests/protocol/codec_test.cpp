// Encode/decode of every message type, and each defect refused with an error that names it.
#include "hf/cp/codec.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/cp/typed.hpp"
#include "pattern.hpp"
#include <cmath>
#include <gtest/gtest.h>
#include <limits>

using namespace hf::cp;
using hf::cp::test::pattern;
using hf::cp::test::same_bits;

namespace {

Message full_message(MessageType type, bool reply) {
  Message m = make_message(type, reply, 42);
  m.item_count = 7;
  m.set("reason", "a line\nand a \\ backslash");
  m.set("t", 0.1);
  m.add_array("x", 2, pattern(7, 2, 3, 1));
  m.add_array("index", 1, std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 0xffffffffu});
  m.add_array("id", 1, std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6, ~0ull});
  m.add_array("f", 3, std::vector<float>(21, -1.5f));
  m.add_array("i", 1, std::vector<std::int32_t>{-1, 2, -3, 4, -5, 6, -7});
  m.add_array("j", 1, std::vector<std::int64_t>{-1, 2, -3, 4, -5, 6, -7});
  m.add_array("mask", 1, std::vector<std::uint8_t>{0, 1, 2, 3, 4, 5, 255});
  return m;
}

// Frames as a peer would receive them (copies, so a test may corrupt them).
std::vector<zmq::message_t> frames_of(const Message& m) {
  return encode(m);
}

std::string decode_error(std::vector<zmq::message_t>& frames) {
  try {
    decode(frames, "solver 'lbm'");
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "";
}

void put_u32(zmq::message_t& f, std::size_t at, std::uint32_t v) {
  std::memcpy(static_cast<unsigned char*>(f.data()) + at, &v, 4);
}

} // namespace

class EveryType : public ::testing::TestWithParam<int> {};

TEST_P(EveryType, SurvivesEncodeDecodeBitForBit) {
  for (bool reply : {false, true}) {
    const Message in = full_message(static_cast<MessageType>(GetParam()), reply);
    auto frames = frames_of(in);
    const Message out = decode(frames, "test");
    EXPECT_EQ(out.type, in.type);
    EXPECT_EQ(out.flags, in.flags);
    EXPECT_EQ(out.window, 42u);
    EXPECT_EQ(out.item_count, 7u);
    EXPECT_EQ(out.meta, in.meta);
    ASSERT_EQ(out.arrays.size(), in.arrays.size());
    for (std::size_t j = 0; j < in.arrays.size(); ++j) {
      EXPECT_EQ(out.arrays[j].name, in.arrays[j].name);
      EXPECT_EQ(out.arrays[j].dtype, in.arrays[j].dtype);
      EXPECT_EQ(out.arrays[j].components, in.arrays[j].components);
      EXPECT_TRUE(out.arrays[j].data == in.arrays[j].data) << in.arrays[j].name;
    }
    EXPECT_TRUE(same_bits(out.array<double>("x", 2), pattern(7, 2, 3, 1)));
  }
}

INSTANTIATE_TEST_SUITE_P(Messages, EveryType, ::testing::Range(1, 10));

TEST(Codec, TypedMessagesRoundTrip) {
  Kinematics k{{0, 2}, {1, 2, 3, 4}, {-0.0, 5e-324, 1e308, -1}, {0.5, -0.5}};
  auto frames = encode(to_message(k, MessageType::Step, 9));
  Kinematics back = kinematics_from(decode(frames, "test"));
  EXPECT_EQ(back.index, k.index);
  EXPECT_TRUE(same_bits(back.x, k.x) && same_bits(back.v, k.v) && same_bits(back.omega, k.omega));
  Hello h{"dem", "dem_solver", "0.1.0", "parallel"};
  auto hf = encode(to_message(h));
  Hello hb = hello_from(decode(hf, "test"));
  EXPECT_EQ(hb.role, "dem");
  EXPECT_EQ(hb.capabilities, "parallel");
}

TEST(Refused, WrongMagic) {
  auto frames = frames_of(full_message(MessageType::Step, false));
  static_cast<char*>(frames[0].data())[0] = 'X';
  EXPECT_NE(decode_error(frames).find("wrong magic"), std::string::npos) << decode_error(frames);
}

TEST(Refused, AnotherMajorVersion) {
  auto frames = frames_of(full_message(MessageType::Hello, false));
  const std::uint16_t major = 2;
  std::memcpy(static_cast<char*>(frames[0].data()) + 4, &major, 2);
  try {
    decode(frames, "solver 'dem'");
    FAIL() << "a major-2 message was accepted";
  } catch (const VersionError& e) {
    EXPECT_NE(std::string(e.what()).find("version 2.0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("solver 'dem'"), std::string::npos) << e.what();
  }
}

TEST(Refused, UnknownMessageType) {
  auto frames = frames_of(full_message(MessageType::Step, false));
  const std::uint16_t type = 77;
  std::memcpy(static_cast<char*>(frames[0].data()) + 8, &type, 2);
  EXPECT_NE(decode_error(frames).find("unknown message type 77"), std::string::npos);
}

TEST(Refused, HeaderShorterThanItsSize) {
  auto frames = frames_of(full_message(MessageType::Step, false));
  zmq::message_t shorter(frames[0].data(), 30);
  frames[0] = std::move(shorter);
  EXPECT_NE(decode_error(frames).find("header is 30 bytes"), std::string::npos);
  auto frames2 = frames_of(full_message(MessageType::Step, false));
  put_u32(frames2[0], 12, 64);
  EXPECT_NE(decode_error(frames2).find("declares header_size 64"), std::string::npos);
}

TEST(Refused, FrameCountDisagreesWithHeader) {
  auto frames = frames_of(full_message(MessageType::Step, false));
  frames.pop_back();
  const std::string e = decode_error(frames);
  EXPECT_NE(e.find("declares 10 frames, received 9"), std::string::npos) << e;
  EXPECT_NE(e.find("STEP"), std::string::npos) << e;
  EXPECT_NE(e.find("solver 'lbm'"), std::string::npos) << e;
}

TEST(Refused, FrameSizeDisagreesWithHeader) {
  auto frames = frames_of(full_message(MessageType::Result, false));
  frames[2] = zmq::message_t(std::string("t=1\n"));
  EXPECT_NE(decode_error(frames).find("metadata frame is 4 bytes"), std::string::npos);
  auto frames2 = frames_of(full_message(MessageType::Result, false));
  frames2[1] = zmq::message_t(std::string(31, '\0'));
  EXPECT_NE(decode_error(frames2).find("manifest frame is 31 bytes"), std::string::npos);
}

TEST(Refused, ArrayLengthDisagreesWithItemCount) {
  auto frames = frames_of(full_message(MessageType::Step, false));
  frames[3] = zmq::message_t(std::string(8 * 2 * 6, '\0'));
  const std::string e = decode_error(frames);
  EXPECT_NE(e.find("array 0 'x': frame is 96 bytes, item_count 7 x 2 x f64 needs 112"),
            std::string::npos)
      << e;
}

TEST(Refused, OversizedFrame) {
  Message m = make_message(MessageType::Step);
  m.item_count = 1000;
  m.add_array("x", 2, std::vector<double>(2000));
  auto frames = encode(m);
  try {
    decode(frames, "solver 'lbm'", 1024);
    FAIL() << "an oversized frame was accepted";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3 is oversized (16000 bytes, limit 1024)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Refused, MissingArrayOrKeyIsNamed) {
  Message m = make_message(MessageType::Result);
  try {
    forces_from(m);
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("required array 'index' is missing"), std::string::npos);
  }
  EXPECT_THROW(m.number("t"), ProtocolError);
}

TEST(Refused, ParticleIdsTwice) {
  ParticleSet set{{4, 9, 4}, {1, 1, 1}, {0, 0, 1, 1, 2, 2}, {0, 0, 0, 0, 0, 0}, {0, 0, 0}};
  const Message m = to_message(set, "initial");
  try {
    particle_set_from(m);
    FAIL() << "two particles with id 4 accepted";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("particle id 4 appears more than once"), std::string::npos)
        << e.what();
  }
  set.id = {4, 9, 5};
  EXPECT_EQ(particle_set_from(to_message(set, "initial")).id, set.id);
}

// NaN or inf in a peer's state, forces or drag was taken: the DEM integrated it and stopped
// with "non-finite position: lower the time step", the LBM with a NaN density. The decoders
// carry any value (the transport tests send every bit pattern); the solvers check the values.
TEST(Refused, ValuesNoStateHas) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto refused = [](auto check, const std::string& words) {
    try {
      check();
      ADD_FAILURE() << "accepted: " << words;
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  ParticleSet set{{1, 2}, {1, 1}, {0, 0, 3, 3}, {0, 0, 0, 0}, {0, 0}};
  set.v[3] = nan;
  const ParticleSet carried = particle_set_from(to_message(set, "initial"));
  EXPECT_TRUE(std::isnan(carried.v[3]));
  refused([&] { require_state("STATIC", carried); },
          "STATIC: v of item 1 is nan, not a finite number");
  set.v[3] = 0;
  set.omega[0] = inf;
  refused([&] { require_state("STATIC", set); }, "omega of item 0 is inf");
  Kinematics k{{0, 1}, {0, 0, 1, 1}, {0, 0, 0, 0}, {0, 0}};
  k.x[2] = -inf;
  refused([&] { require_state("STEP", k); }, "STEP: x of item 1 is -inf");
  Forces f{{0, 1}, {0, 0, 0, 0}, {0, 0}, {1, 1, 1, 1}};
  f.force[1] = nan;
  refused([&] { require_state("RESULT", f); }, "force of item 0 is nan");
  f.force[1] = 0;
  f.drag[2] = -1;
  refused([&] { require_state("RESULT", f); }, "drag of item 1 is -1, negative");
  f.drag[2] = 0;
  require_state("RESULT", f);
  require_state("STEP", Kinematics{{0}, {0, 0}, {0, 0}, {0}});
}

// PROTOCOL.md section 6: per-particle rows in increasing index order. A repeated index passed,
// and the particle it stood in for stayed frozen.
TEST(Refused, IndexRowsThatDoNotIncrease) {
  for (const std::vector<std::uint32_t>& index :
       {std::vector<std::uint32_t>{0, 0}, std::vector<std::uint32_t>{1, 0}}) {
    const Kinematics k{index, {0, 0, 1, 1}, {0, 0, 0, 0}, {0, 0}};
    const Forces f{index, {0, 0, 0, 0}, {0, 0}, {}};
    try {
      kinematics_from(to_message(k, MessageType::Result, 0));
      ADD_FAILURE() << "kinematics accepted";
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find("RESULT: index rows must increase, but row 1 has"),
                std::string::npos)
          << e.what();
    }
    EXPECT_THROW(forces_from(to_message(f, MessageType::Step, 0)), ProtocolError);
  }
  EXPECT_EQ(forces_from(to_message(Forces{{0, 5}, {0, 0, 0, 0}, {0, 0}, {}}, MessageType::Step, 0))
                .index.size(),
            2u);
}

// Section 5: numbers as %.17g writes them, integers as digits, nothing else.
TEST(Refused, NumbersInAnyOtherForm) {
  Message m = make_message(MessageType::Config);
  for (const char* good : {"1", "-2.5", "+.5", "1e-300", "4.9406564584124654e-324", "nan"}) {
    m.set("v", std::string(good));
    EXPECT_NO_THROW(m.number("v")) << good;
  }
  for (const char* bad :
       {"", " 5", "5 ", "0x10", "inf", "infinity", "1_0", "1e", ".", "e5", "1e999"}) {
    m.set("v", std::string(bad));
    EXPECT_THROW(m.number("v"), ProtocolError) << "'" << bad << "'";
  }
  for (const char* bad : {" 5", "+", "1.0", "1e3", "99999999999999999999"}) {
    m.set("v", std::string(bad));
    EXPECT_THROW(m.integer("v"), ProtocolError) << "'" << bad << "'";
  }
  m.set("v", std::string("-12"));
  EXPECT_EQ(m.integer("v"), -12);
}

TEST(Refused, MalformedMetadata) {
  EXPECT_THROW(decode_meta("novalue\n"), ProtocolError);
  EXPECT_THROW(decode_meta("k=bad \\x escape\n"), ProtocolError);
  EXPECT_THROW(decode_meta("k=1\nk=2\n"), ProtocolError);
  EXPECT_EQ(decode_meta("a=1\\nb\\\\\nc=").at("a"), "1\nb\\");
}

// PROTOCOL.md section 5: metadata values are UTF-8; an ERROR's reason may quote any bytes.
TEST(Refused, MetadataThatIsNotUtf8) {
  try {
    decode_meta("role=lbm\nname=caf\xe9\n");
    ADD_FAILURE() << "not refused";
  } catch (const ProtocolError& e) {
    EXPECT_STREQ(e.what(), "metadata line 2: the value of 'name' is not UTF-8 (byte 4)");
  }
  Message m = make_message(MessageType::Hello);
  m.set("name", std::string("caf\xe9"));
  EXPECT_THROW(encode(m), std::invalid_argument);
  auto frames = encode(make_error("case c.toml:3: caf\xe9 \xC3\xA9"));
  EXPECT_EQ(decode(frames, "test").text("reason"), "case c.toml:3: caf\xEF\xBF\xBD \xC3\xA9");
}

TEST(Metadata, EveryFiniteDoubleSurvivesTheText) {
  Message m = make_message(MessageType::Result);
  for (double v :
       {4.9406564584124654e-324, 1e-310, -2.2250738585072014e-308, 1.7976931348623157e308, 0.1}) {
    m.set("v", v);
    EXPECT_EQ(m.number("v"), v);
  }
  m.set("v", std::string("1e999"));
  EXPECT_THROW(m.number("v"), ProtocolError);
}

TEST(Codec, ALongerHeaderFromALaterMinorIsAccepted) {
  auto frames = encode(full_message(MessageType::Step, false));
  std::vector<unsigned char> longer(64, 0);
  std::memcpy(longer.data(), frames[0].data(), kHeaderSize);
  const std::uint32_t size = 64;
  std::memcpy(longer.data() + 12, &size, 4);
  frames[0] = zmq::message_t(longer.data(), longer.size());
  const Message m = decode(frames, "solver 'lbm'");
  EXPECT_EQ(m.item_count, 7u);
  EXPECT_TRUE(same_bits(m.array<double>("x", 2), pattern(7, 2, 3, 1)));
}
