// Case reading: every defect refused with the file, line and reason.
#include "hf/case_file.hpp"
#include "hf/errors.hpp"
#include <gtest/gtest.h>

using namespace hf;

namespace {

Schema lbm_schema() {
  Schema s;
  s.name = "lbm";
  s.params = {Param::real("tau", "1", "BGK relaxation time").def("0.8").above(0.5),
              Param::integer("nx", "lattice nodes along x").at_least(3),
              Param::text("collision", "collision operator", {"bgk", "trt"}).def("\"bgk\""),
              Param::boolean("float", "single precision").def("false"),
              Param::reals("origin", "m", "lower-left corner", 2).def("[0.0, 0.0]")};
  s.tables = {"injection"};
  s.table_arrays = {"disc"};
  return s;
}

Schema disc_schema() {
  Schema s;
  s.name = "lbm.disc";
  s.params = {Param::real("radius", "m", "disc radius").above(0)};
  return s;
}

std::string error_of(const std::string& text, std::vector<std::string> overrides = {}) {
  try {
    CaseFile c = CaseFile::from_text(text, "case.toml", overrides);
    c.allow_sections({"lbm", "dem", "coupling", "output"});
    Section s = c.section("lbm", lbm_schema());
    for (auto& d : s.table_array("disc", disc_schema())) d.real("radius");
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(CaseFile, ReadsValuesAndDefaults) {
  CaseFile c = CaseFile::from_text(
      "[lbm]\nnx = 64\ncollision = \"trt\"\n[[lbm.disc]]\nradius = 2\n", "case.toml");
  Section s = c.section("lbm", lbm_schema());
  EXPECT_EQ(s.integer("nx"), 64);
  EXPECT_DOUBLE_EQ(s.real("tau"), 0.8);
  EXPECT_EQ(s.text("collision"), "trt");
  EXPECT_FALSE(s.flag("float"));
  EXPECT_EQ(s.reals("origin"), (std::vector<double>{0.0, 0.0}));
  EXPECT_FALSE(s.given("tau"));
  auto discs = s.table_array("disc", disc_schema());
  ASSERT_EQ(discs.size(), 1u);
  EXPECT_DOUBLE_EQ(discs[0].real("radius"), 2.0);
}

TEST(CaseFile, UnknownKeyNamesLineAndSuggests) {
  const std::string e = error_of("[lbm]\nnx = 64\ntua = 0.9\n");
  EXPECT_NE(e.find("case.toml:3: [lbm] tua unknown key (did you mean 'tau'?)"), std::string::npos)
      << e;
}

TEST(CaseFile, OutOfRangeNamesRangeAndDoc) {
  const std::string e = error_of("[lbm]\nnx = 64\n\ntau = 0.5\n");
  EXPECT_NE(e.find("case.toml:4: [lbm] tau = 0.5 is out of range (0.5, inf) (BGK relaxation time)"),
            std::string::npos)
      << e;
}

TEST(CaseFile, InfiniteOrNanRefusedEvenWhereTheRangeIsOpen) {
  // tau's range (0.5, inf) is open above; origin has no range at all.
  EXPECT_EQ(error_of("[lbm]\nnx = 64\ntau = inf\n"),
            "case.toml:3: [lbm] tau = inf must be a finite number within a double's range (BGK "
            "relaxation time)");
  EXPECT_EQ(error_of("[lbm]\nnx = 64\norigin = [0.0, -inf]\n"),
            "case.toml:3: [lbm] origin = -inf must be a finite number within a double's range "
            "(lower-left corner)");
  EXPECT_EQ(error_of("[lbm]\nnx = 64\norigin = [nan, 0.0]\n"),
            "case.toml:3: [lbm] origin = nan must be a finite number within a double's range "
            "(lower-left corner)");
  // A literal past a double's range, which the TOML reader makes the largest double, was taken.
  const std::string huge = error_of("[lbm]\nnx = 64\ntau = 1e999\n");
  EXPECT_NE(huge.find("case.toml:3: [lbm] tau = 1.79769313486232e+308 must be a finite number"),
            std::string::npos)
      << huge;
}

TEST(CaseFile, IntegersBeyondAnIntRefused) {
  EXPECT_EQ(error_of("[lbm]\nnx = 4294967298\n"),
            "case.toml:2: [lbm] nx = 4294967298 is out of range [3, 2147483647] (lattice nodes "
            "along x)");
  EXPECT_EQ(error_of("[lbm]\nnx = 2147483647\n"), "");
}

TEST(CaseFile, WrongTypeAndChoice) {
  EXPECT_NE(error_of("[lbm]\nnx = 6.5\n").find("nx must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[lbm]\nnx = 8\ncollision = \"mrt\"\n").find("is not one of: bgk, trt"),
            std::string::npos);
  EXPECT_NE(error_of("[lbm]\nnx = 8\norigin = [1]\n").find("must have 2 numbers"),
            std::string::npos);
}

TEST(CaseFile, MissingRequiredKey) {
  EXPECT_NE(error_of("[lbm]\ntau = 0.7\n").find("missing required key 'nx'"), std::string::npos);
}

TEST(CaseFile, NestedTableChecked) {
  const std::string e = error_of("[lbm]\nnx = 8\n[[lbm.disc]]\nradius = -1\n");
  EXPECT_NE(e.find("case.toml:4: [lbm.disc] radius = -1 is out of range"), std::string::npos) << e;
}

TEST(CaseFile, UnknownSectionAndSyntaxError) {
  EXPECT_NE(error_of("[lbn]\nnx = 8\n").find("unknown section or top-level key 'lbn'"),
            std::string::npos);
  EXPECT_NE(error_of("[lbm\nnx = 8\n").find("not valid TOML"), std::string::npos);
}

TEST(CaseFile, OverridesApplyAndAreNamedInErrors) {
  CaseFile c =
      CaseFile::from_text("[lbm]\nnx = 64\n", "case.toml", {"lbm.tau=0.9", "lbm.collision=trt"});
  Section s = c.section("lbm", lbm_schema());
  EXPECT_DOUBLE_EQ(s.real("tau"), 0.9);
  EXPECT_EQ(s.text("collision"), "trt");
  const std::string e = error_of("[lbm]\nnx = 64\n", {"lbm.tau=0.2"});
  EXPECT_NE(e.find("--set lbm.tau=0.2: [lbm] tau = 0.2 is out of range"), std::string::npos) << e;
  EXPECT_NE(error_of("[lbm]\nnx = 64\n", {"lbm.tau"}).find("expected section.key=value"),
            std::string::npos);
}

TEST(CaseFile, ALongValueOrKeyIsShownByItsStartAndLength) {
  const std::string x(5000, 'x');
  // The last one the parser cannot read at all: its message quotes the line.
  for (const std::string& o :
       {"lbm.collision=" + x, "lbm." + x + "=1", x + ".tau=1", x, "lbm.a b=" + x}) {
    const std::string e = error_of("[lbm]\nnx = 64\n", {o});
    EXPECT_LT(e.size(), 1000u) << e.substr(0, 1000); // of an input of 5000 and more
    EXPECT_NE(
        e.find("--set " + o.substr(0, 60) + "... (" + std::to_string(o.size()) + " characters)"),
        std::string::npos)
        << e;
  }
  // Up to 80 characters a value is shown whole.
  const std::string v(66, 'y');
  EXPECT_NE(
      error_of("[lbm]\nnx = 64\n", {"lbm.collision=" + v})
          .find("--set lbm.collision=" + v + ": [lbm] collision = \"" + v + "\" is not one of"),
      std::string::npos);
}

TEST(CaseFile, FolderOrMissingFileRefused) {
  auto load_error = [](const std::string& path) {
    try {
      CaseFile::load(path, {});
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string folder = ::testing::TempDir();
  EXPECT_EQ(load_error(folder), folder + ": is a folder, not a case file");
  EXPECT_EQ(load_error(folder + "/no_such_case.toml"),
            folder + "/no_such_case.toml: cannot open the case file");
}

TEST(CaseFile, NestingTooDeepForTheParserRefused) {
  const std::string deep = "[lbm]\nnx = 64\norigin = " + std::string(10000, '[') + "0.0" +
                           std::string(10000, ']') + "\n";
  EXPECT_EQ(error_of(deep), "case.toml: arrays or inline tables nested more than 64 deep");
  const std::string braces = "[lbm]\nnx = 64\nx = " + std::string(100, '{') + "\n";
  EXPECT_EQ(error_of(braces), "case.toml: arrays or inline tables nested more than 64 deep");
  // Brackets in strings, comments and table headers are not nesting.
  EXPECT_EQ(error_of("[lbm] # " + std::string(100, '[') +
                     "\nnx = 64\ncollision = \"bgk\"\n"
                     "[[lbm.disc]]\nradius = 1.0\n"),
            "");
  EXPECT_NE(error_of("[lbm]\nnx = 64\ncollision = '" + std::string(100, '[') + "'\n")
                .find("is not one of"),
            std::string::npos);
  EXPECT_NE(error_of("[lbm]\nnx = 64\ncollision = \"\\\"" + std::string(100, '{') + "\"\n")
                .find("is not one of"),
            std::string::npos);
  EXPECT_EQ(error_of("[lbm]\nnx = 64\n", {"lbm.origin=" + std::string(100, '[')}),
            "--set lbm.origin=" + std::string(49, '[') +
                "... (111 characters): arrays or inline tables nested more than 64 deep");
  EXPECT_EQ(error_of("[lbm]\nnx = 64\n", {"lbm.tau=0.9\n[dem]\nx = 1"}),
            "--set lbm.tau=0.9\n[dem]\nx = 1: a --set must be on one line");
}

// TOML is UTF-8, and the case text crosses the protocol as UTF-8 metadata.
TEST(CaseFile, TextThatIsNotUtf8IsRefusedWithItsPlace) {
  EXPECT_EQ(error_of("[lbm]\ntau = 0.8\n# caf\xe9\n"),
            "case.toml:3: byte 0xe9 at column 6 is not UTF-8; a case file is UTF-8 text "
            "(convert it, e.g. with iconv)");
  EXPECT_EQ(error_of("[lbm]\nnx = 5\n", {"lbm.collision=\"b\xffgk\""}),
            "--set lbm.collision=\"b\xEF\xBF\xBDgk\": not UTF-8 text (each byte that is not "
            "shows as U+FFFD)");
  // Well-formed text in any script passes.
  EXPECT_EQ(error_of("[lbm]\nnx = 5\n# \xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\n"), "");
}
