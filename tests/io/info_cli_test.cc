// `mkpose info` end to end: runs the built binary on sequences that the
// fixture writes with the io writers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>

#include "mkpose/io/recording.h"
#include "sequence_fixture.h"

namespace mkpose {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::FixtureOptions;
using testing::FreshDir;
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int status = -1;
  std::string out;  // stdout and stderr
};

Result RunMkpose(const std::string& args) {
#ifndef MKPOSE_BINARY
  ADD_FAILURE() << "MKPOSE_BINARY not defined";
  return {};
#else
  const std::string command = std::string("'") + MKPOSE_BINARY + "' " + args + " 2>&1";
  Result r;
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
#endif
}

class InfoCli : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef MKPOSE_BINARY
    GTEST_SKIP()
        << "the mkpose binary is not part of this build (MKPOSE_MODULES without exe)";
#endif
  }
};

TEST_F(InfoCli, SummarisesAValidSequence) {
  FixtureOptions o;
  o.kinects = 4;
  o.frames = 6;
  const auto seq = testing::WriteFixtureSequence(FreshDir("info_ok"), o);
  const Result r = RunMkpose("info " + seq.dir.string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("kinects    4"));
  EXPECT_THAT(r.out, HasSubstr("depth raw11_pgm 64x48, colour bayer_grbg 64x48"));
  EXPECT_THAT(r.out, HasSubstr("frame sets 6 (6 with all 4 Kinects)"));
  // Kinect phases 0, 7, 14, 21 ms: every set spreads 21 ms.
  EXPECT_THAT(r.out, HasSubstr("max 21.0 ms"));
  EXPECT_THAT(r.out, HasSubstr("     6 frames   30.000 Hz"));
  EXPECT_THAT(r.out, HasSubstr("40 frames (1..40) at 100 Hz"));
  EXPECT_THAT(r.out, HasSubstr("Worker1: 20 of 20 joints; frames unseen: LElbow 3"));
  EXPECT_THAT(r.out, HasSubstr("rgb-ir 1.266, world 1.030"));
  EXPECT_THAT(r.out, HasSubstr("3 INDEX entries of other kinds ignored"));
  EXPECT_THAT(r.out, HasSubstr("valid"));
}

TEST_F(InfoCli, SummarisesAForegroundOnlySequence) {
  const auto seq = testing::WriteForegroundFixture(FreshDir("info_fg"), 5, 100);
  const Result r = RunMkpose("info " + seq.dir.string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("frame sets 5 clouds"));
  EXPECT_THAT(
      r.out,
      HasSubstr("points per cloud median 99, min 99, max 99; 5 NaN points dropped"));
  EXPECT_THAT(r.out, HasSubstr("5 of 5 frame sets inside its span"));
}

// A recording whose colour frames are of the other encoding than
// sequence.yml says: valid (kinds a reader does not use are ignored), but
// info warns, since the vote would have no flow from it.
TEST_F(InfoCli, WarnsOfAKinectWithoutColourOfTheDeclaredEncoding) {
  FixtureOptions o;
  o.kinects = 1;
  o.frames = 3;
  o.truth = false;
  const auto seq = testing::WriteFixtureSequence(FreshDir("info_colour_kind"), o);
  std::ifstream in(seq.dir / "sequence.yml");
  std::string yml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = yml.find("bayer_grbg");
  ASSERT_NE(at, std::string::npos);
  yml.replace(at, 10, "rgb24");
  std::ofstream(seq.dir / "sequence.yml") << yml;
  const Result r = RunMkpose("info " + seq.dir.string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out,
              HasSubstr("warning: no colour frame of color_encoding rgb24 (r-*.ppm)"));
  EXPECT_THAT(r.out, HasSubstr("is color_encoding right?"));
}

TEST_F(InfoCli, HelpAndUsage) {
  Result r = RunMkpose("info --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("usage: mkpose info SEQUENCE"));
  r = RunMkpose("info");
  EXPECT_EQ(r.status, 2);
  r = RunMkpose("info --bogus x");
  EXPECT_EQ(r.status, 2);
}

// Each broken sequence: exit 1, one message naming the file, no summary.
TEST_F(InfoCli, BadInputExitsOneNamingTheFile) {
  FixtureOptions o;
  o.kinects = 2;
  o.frames = 3;
  const struct {
    const char* name;
    std::function<std::string(const fs::path&)> breaker;  // returns the file to be named
    const char* expect;
  } cases[] = {
      {"missing_dir",
       [](const fs::path& d) {
         fs::remove_all(d);
         return d.string();
       },
       "not found"},
      {"missing_calibration",
       [](const fs::path& d) {
         fs::remove(d / "calibration" / "kinect1.yml");
         return (d / "calibration" / "kinect1.yml").string();
       },
       "not found"},
      {"missing_frame",
       [](const fs::path& d) {
         std::ifstream in(d / "kinect0" / "INDEX.txt");
         std::string first;
         std::getline(in, first);
         fs::remove(d / "kinect0" / first);
         return (d / "kinect0" / "INDEX.txt").string();
       },
       "line 1"},
      {"truncated_colour",
       [](const fs::path& d) {
         std::ifstream in(d / "kinect1" / "INDEX.txt");
         std::string l;
         while (std::getline(in, l) && l[0] != 'b') {
         }
         fs::resize_file(d / "kinect1" / l, 200);
         return (d / "kinect1" / l).string();
       },
       "truncated"},
      {"bad_csv_row",
       [](const fs::path& d) {
         std::ofstream(d / "vicon" / "skeleton.csv", std::ios::app) << "41,0,abc\n";
         return (d / "vicon" / "skeleton.csv").string();
       },
       "line 46"},
      {"bad_yaml",
       [](const fs::path& d) {
         std::ofstream(d / "sequence.yml") << "%YAML:1.0\n---\nkinects: 2\n";
         return (d / "sequence.yml").string();
       },
       "missing key"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const auto seq =
        testing::WriteFixtureSequence(FreshDir(std::string("info_") + c.name), o);
    const std::string file = c.breaker(seq.dir);
    const Result r = RunMkpose("info " + seq.dir.string());
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_THAT(r.out,
                AllOf(HasSubstr(file), HasSubstr(c.expect), Not(HasSubstr("valid\n"))));
  }
}

}  // namespace
}  // namespace mkpose
