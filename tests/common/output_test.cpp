// Output: HDF5 and XDMF read back, the .xmf and the time series on disk are always whole, and
// standalone outputs fall on their interval.
#include "hf/errors.hpp"
#include "hf/h5_file.hpp"
#include "hf/replace_file.hpp"
#include "hf/series_csv.hpp"
#include "hf/step_count.hpp"
#include "hf/xdmf.hpp"
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <limits>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>

using namespace hf;

namespace {
std::string temp_path(const std::string& name) {
  return "/tmp/hf_output_test_" + std::to_string(::getpid()) + "_" + name;
}
} // namespace

TEST(H5File, WritesGroupsDatasetsAndAttributesThatReadBack) {
  const std::string path = temp_path("a.h5");
  {
    H5File f = H5File::create(path);
    f.attribute("/", "solver", std::string("test"));
    const std::vector<double> rho = {1, 2, 3, 4, 5, 6};
    f.write("/fields/00000010/rho", {2, 3}, rho.data());
    f.attribute("/fields/00000010", "time", 0.25);
    f.close();
  }
  {
    // Appending after a close keeps what was there.
    H5File f = H5File::append(path);
    const std::vector<std::uint8_t> kind = {0, 1, 2};
    f.write("/fields/00000020/kind", {3}, kind.data());
  }
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  std::vector<double> back(6);
  const hid_t set = H5Dopen2(file, "/fields/00000010/rho", H5P_DEFAULT);
  ASSERT_GE(set, 0);
  H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data());
  H5Dclose(set);
  EXPECT_EQ(back, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_GT(H5Lexists(file, "/fields/00000020", H5P_DEFAULT), 0);
  double t = 0;
  const hid_t attr = H5Aopen_by_name(file, "/fields/00000010", "time", H5P_DEFAULT, H5P_DEFAULT);
  H5Aread(attr, H5T_NATIVE_DOUBLE, &t);
  H5Aclose(attr);
  EXPECT_EQ(t, 0.25);
  H5Fclose(file);
  std::remove(path.c_str());
}

TEST(H5File, CannotCreateInAMissingFolderIsARunError) {
  EXPECT_THROW(H5File::create("/nonexistent-folder/x.h5"), RunError);
}

TEST(Xdmf, LatticeIsAOneLayer3DCoRectMeshAndTheFileIsReplacedWhole) {
  const std::string g = lattice_grid(
      "lbm_00000010", 40, 20, 0.001, 0.0005, 0.0025,
      {{"rho", "lbm.h5:/fields/00000010/rho"}, {"u", "lbm.h5:/fields/00000010/u", 3}}, 0.01);
  EXPECT_NE(g.find("TopologyType=\"3DCoRectMesh\" Dimensions=\"1 20 40\""), std::string::npos);
  EXPECT_NE(g.find("Dimensions=\"1 20 40 3\""), std::string::npos);
  // Origin is z y x: the lattice at z = -dx/2, then y0, then x0.
  EXPECT_NE(g.find(">-0.0005 0.0025 0.0005<"), std::string::npos);
  const std::string p = points_grid("particles", 30, "dem.h5:/x", "dem.h5:/conn", {}, NAN);
  EXPECT_NE(p.find("NumberOfElements=\"30\" NodesPerElement=\"1\""), std::string::npos);
  const std::string path = temp_path("a.xmf");
  write_xdmf(path, "lbm", {g});
  write_xdmf(path, "lbm", {g, g});
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  EXPECT_EQ(text.rfind("</Xdmf>\n"), text.size() - 8);
  std::size_t grids = 0;
  for (std::size_t at = 0; (at = text.find("<Grid Name=\"lbm_00000010\"", at)) != std::string::npos;
       ++at)
    ++grids;
  EXPECT_EQ(grids, 2u);
  std::remove(path.c_str());
}

// What run.xmf takes from a solver: the grids the solvers write pass, broken ones say why.
TEST(Xdmf, XmlFaultFindsWhatBreaksAFragment) {
  const std::string grid =
      hf::lattice_grid("fluid", 4, 3, 0.5, 0.0, 0.0, {{"u", "lbm.h5:/fields/00000000/u", 3}}, 1.0);
  const std::string points = hf::points_grid("particles", 3, "dem.h5:/x", "dem.h5:/conn", {}, 1.0);
  EXPECT_EQ(hf::xml_fault(grid), "") << grid;
  EXPECT_EQ(hf::xml_fault(hf::spatial_collection("step", {grid, points}, 1.0)), "");
  EXPECT_EQ(hf::xml_fault("<Grid Name=\"a>b\"><!-- x --><Time Value=\"1\"/></Grid>"), "");
  EXPECT_EQ(hf::xml_fault("<?xml version=\"1.0\"?><Grid><!-- don't --><![CDATA[<a']]></Grid>"), "");
  EXPECT_EQ(hf::xml_fault("<Grid><!-- open"), "<!-- from offset 6 never ends");
  EXPECT_EQ(hf::xml_fault("<Grid Name=\"x\"><oops></Grid>"), "</Grid> closes <oops>");
  EXPECT_EQ(hf::xml_fault("<Grid><Time/>"), "<Grid> is never closed");
  EXPECT_EQ(hf::xml_fault("</Grid>"), "</Grid> closes nothing");
  EXPECT_EQ(hf::xml_fault("<Grid Name=\"x></Grid>"), "a tag from offset 0 never ends");
}

namespace {
std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A full disk, played by a limit on the size of the files this process writes: a write past it
// fails (EFBIG) instead of raising SIGXFSZ, until the limit goes out of scope.
class FileSizeLimit {
public:
  explicit FileSizeLimit(rlim_t bytes) : previous_(std::signal(SIGXFSZ, SIG_IGN)) {
    if (getrlimit(RLIMIT_FSIZE, &before_) != 0) return;
    rlimit small = before_;
    small.rlim_cur = bytes;
    set_ = setrlimit(RLIMIT_FSIZE, &small) == 0;
  }
  ~FileSizeLimit() {
    if (set_) setrlimit(RLIMIT_FSIZE, &before_);
    std::signal(SIGXFSZ, previous_);
  }
  bool set() const { return set_; }

private:
  rlimit before_{};
  void (*previous_)(int);
  bool set_ = false;
};
} // namespace

// A file the disk cannot take in full leaves the old one whole and no temporary file: the check
// came before the close, where a full disk may only show, so a cut file could replace a whole one
// (an audit left run.json.tmp empty on a full disk). The full disk is a file size limit here.
TEST(ReplaceFile, ACutWriteLeavesTheOldFileWhole) {
  const std::string path = temp_path("summary.json");
  replace_file(path, "old", "run summary");
  EXPECT_EQ(read_all(path), "old");
  bool thrown = false;
  {
    const FileSizeLimit limit(512);
    ASSERT_TRUE(limit.set());
    try {
      // Less than the stream's buffer: the failure shows only at the close.
      replace_file(path, std::string(1000, 'x'), "run summary");
    } catch (const RunError& e) {
      thrown = true;
      EXPECT_NE(std::string(e.what()).find("cannot write the run summary"), std::string::npos);
    }
  }
  EXPECT_TRUE(thrown);
  EXPECT_EQ(read_all(path), "old");
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  replace_file(path, "new", "run summary");
  EXPECT_EQ(read_all(path), "new");
  std::remove(path.c_str());
}

TEST(SeriesCsv, EachRowIsOnDiskWholeAsSoonAsItEnds) {
  const std::string path = temp_path("series.csv");
  {
    SeriesCsv s(path);
    s.add("time,%s", "value");
    s.end_row();
    EXPECT_EQ(read_all(path), "time,value\n");
    s.add("%.3g,", 0.5);
    EXPECT_EQ(read_all(path), "time,value\n"); // a row not yet ended stays out
    // A piece longer than the formatting buffer.
    s.add("%s", std::string(1000, '7').c_str());
    s.end_row();
    EXPECT_EQ(read_all(path), "time,value\n0.5," + std::string(1000, '7') + "\n");
  }
  std::remove(path.c_str());
}

TEST(SeriesCsv, ARowTheDiskCannotTakeLeavesTheRowsBeforeIt) {
  // With a file-size limit in place of a full disk, rows go out until one does not fit: the file
  // keeps the whole rows before it, and the error names the file.
  const std::string path = temp_path("full.csv");
  std::string error;
  int rows = 0;
  {
    const FileSizeLimit limit(1000);
    ASSERT_TRUE(limit.set());
    try {
      SeriesCsv s(path);
      for (; rows < 100; ++rows) {
        s.add("%d,%s", rows, std::string(30, 'x').c_str()); // 33 to 34 bytes a row
        s.end_row();
      }
    } catch (const RunError& e) {
      error = e.what();
    }
  }
  EXPECT_NE(error.find(path + ": cannot write the time series"), std::string::npos) << error;
  EXPECT_NE(error.find("it ends at its last whole row"), std::string::npos) << error;
  const std::string text = read_all(path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), rows);
  EXPECT_GT(rows, 20);
  std::remove(path.c_str());
}

TEST(SeriesCsv, AFolderThatIsNotThereIsNamed) {
  try {
    SeriesCsv s("/nonexistent-folder/series.csv");
    FAIL() << "created";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/series.csv: cannot create"),
              std::string::npos);
  }
}

namespace {
// The steps a run of `steps` steps writes its outputs at, in chunks of at most `chunk` steps
// that stop at each output, as the standalone loops take them.
std::vector<std::int64_t> output_steps(double interval, double dt, std::int64_t steps,
                                       std::int64_t chunk) {
  OutputSchedule outputs(interval, dt, steps);
  std::vector<std::int64_t> at;
  for (std::int64_t done = 0; done < steps;) {
    done += std::min({chunk, steps - done, outputs.next() - done});
    if (outputs.due(done)) at.push_back(done);
  }
  return at;
}
} // namespace

TEST(OutputSchedule, OutputsStayOnTheIntervalWhenItIsNoWholeNumberOfSteps) {
  // 0.3 / dt = 307.2 steps: a fixed 307 steps between outputs put the 50th at 14.99, not 15, and
  // gave 101 outputs after the first instead of 100.
  const double dt = 0.3 / 307.2, interval = 0.3;
  const std::int64_t steps = step_count("test:", 30.0, dt);
  for (const std::int64_t chunk : {std::int64_t(1), std::int64_t(50), std::int64_t(1000)}) {
    const std::vector<std::int64_t> at = output_steps(interval, dt, steps, chunk);
    ASSERT_EQ(at.size(), 100u) << chunk;
    for (std::size_t m = 0; m < at.size(); ++m)
      EXPECT_LE(std::abs(double(at[m]) * dt - double(m + 1) * interval), 0.5 * dt + 1e-12)
          << "output " << m + 1;
    EXPECT_EQ(at.back(), steps);
  }
}

TEST(OutputSchedule, AnIntervalBelowAStepWritesEveryStepAndOnePastTheRunTheLastOnly) {
  EXPECT_EQ(output_steps(0.1, 1.0, 5, 3), (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(output_steps(1e300, 1e-3, 1000, 7), (std::vector<std::int64_t>{1000}));
  EXPECT_EQ(output_steps(2.0, 1.0, 5, 10), (std::vector<std::int64_t>{2, 4, 5}));
}

TEST(StepCount, AStepNoRunCanTakeIsRefusedNotRunAsNoStep) {
  // An infinite step (no stiffness anywhere bounds the DEM's) cast to a count gave zero steps.
  for (const double dt : {std::numeric_limits<double>::infinity(), 0.0, -1.0,
                          std::numeric_limits<double>::quiet_NaN()}) {
    try {
      step_count("case.toml: [dem]", 1.0, dt);
      ADD_FAILURE() << dt;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("case.toml: [dem] the time step comes out as"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(step_count("x:", 1.0, 0.25), 4);
}
