// The UTF-8 checks of hf/utf8.hpp against Unicode's table of well-formed sequences (Unicode 15,
// section 3.9, table 3-7).
#include "hf/utf8.hpp"
#include <gtest/gtest.h>

using namespace hf;

TEST(Utf8, WellFormedSequencesHaveTheirLength) {
  EXPECT_EQ(utf8_sequence_length("a"), 1u);
  EXPECT_EQ(utf8_sequence_length("\xC2\x80"), 2u);         // U+0080
  EXPECT_EQ(utf8_sequence_length("\xE0\xA0\x80"), 3u);     // U+0800
  EXPECT_EQ(utf8_sequence_length("\xED\x9F\xBF"), 3u);     // U+D7FF, below the surrogates
  EXPECT_EQ(utf8_sequence_length("\xF0\x90\x80\x80"), 4u); // U+10000
  EXPECT_EQ(utf8_sequence_length("\xF4\x8F\xBF\xBF"), 4u); // U+10FFFF
}

TEST(Utf8, IllFormedSequencesAreRefused) {
  EXPECT_EQ(utf8_sequence_length(""), 0u);
  EXPECT_EQ(utf8_sequence_length("\x80"), 0u);             // a lone continuation byte
  EXPECT_EQ(utf8_sequence_length("\xC0\xAF"), 0u);         // overlong '/'
  EXPECT_EQ(utf8_sequence_length("\xE0\x9F\xBF"), 0u);     // overlong U+07FF
  EXPECT_EQ(utf8_sequence_length("\xED\xA0\x80"), 0u);     // surrogate U+D800
  EXPECT_EQ(utf8_sequence_length("\xF0\x8F\xBF\xBF"), 0u); // overlong U+FFFF
  EXPECT_EQ(utf8_sequence_length("\xF4\x90\x80\x80"), 0u); // past U+10FFFF
  EXPECT_EQ(utf8_sequence_length("\xF5\x80\x80\x80"), 0u);
  EXPECT_EQ(utf8_sequence_length("\xE2\x82"), 0u);     // cut short
  EXPECT_EQ(utf8_sequence_length("\xE2\x28\xA1"), 0u); // a second byte that is not one
}

TEST(Utf8, TheFirstBadByteIsFoundAndReplaced) {
  EXPECT_EQ(invalid_utf8_at("caf\xC3\xA9"), std::string_view::npos);
  EXPECT_EQ(invalid_utf8_at("caf\xE9!"), 3u);
  EXPECT_EQ(valid_utf8("a\xFF\xC3\xA9\xE2\x82"), "a\xEF\xBF\xBD\xC3\xA9\xEF\xBF\xBD\xEF\xBF\xBD");
  EXPECT_EQ(invalid_utf8_at(valid_utf8("\xF4\x90\x80\x80 \xED\xA0\x80")), std::string_view::npos);
}
