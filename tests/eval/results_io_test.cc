#include "mkpose/eval/results_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "mkpose/eval/json.h"
#include "mkpose/util/error.h"
#include "results_fixture.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace {

using testing::FixtureSpec;
using testing::ScratchDir;
using testing::WriteFixtureResults;

std::string ErrorOf(const fs::path& dir, ResultsNeed need = ResultsNeed::kFull) {
  try {
    ReadResultsFolder(dir, need);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ResultsIo, ReadsACompleteFolder) {
  fs::path dir = ScratchDir("results_io_complete") / "run";
  FixtureSpec spec;
  spec.subjects = {"Worker1", "Worker2"};
  WriteFixtureResults(dir, spec);
  ResultsFolder r = ReadResultsFolder(dir);
  EXPECT_EQ(r.config.Get("sequence_name"), "tpose");
  EXPECT_EQ(r.config.Option("cloud.voxel.leaf_size_m"), "0.03");
  EXPECT_TRUE(r.config.HasOption("mvs.enabled"));
  EXPECT_FALSE(r.config.HasOption("nope"));
  ASSERT_EQ(r.joints.size(), 42u);  // 2 subjects x (20 joints + All)
  EXPECT_EQ(r.joints[0].joint, "Head");
  EXPECT_NEAR(r.joints[0].median_m, 0.140, 1e-9);
  EXPECT_EQ(r.joints[21].subject, "Worker2");
  EXPECT_NEAR(r.Figure("error_vicon_m.median"), 0.140, 1e-9);
  EXPECT_TRUE(std::isnan(r.Figure("error_vicon_m.nope")));
  EXPECT_TRUE(r.has_frames && r.has_latency && r.has_graph && r.has_labels);
  EXPECT_EQ(r.frames.rows.size(), 40u);
  EXPECT_FALSE(r.has_views);
}

TEST(ResultsIo, EmptyCellsAreNotEvaluated) {
  fs::path dir = ScratchDir("results_io_notruth") / "run";
  FixtureSpec spec;
  spec.truth = false;
  spec.mvs = false;
  WriteFixtureResults(dir, spec);
  ResultsFolder r = ReadResultsFolder(dir);
  EXPECT_TRUE(std::isnan(r.joints[0].truth_median_m));
  EXPECT_TRUE(std::isnan(r.Figure("error_truth_m.median")));
  EXPECT_FALSE(r.has_graph);
}

TEST(ResultsIo, RefusesIncompleteFolders) {
  fs::path root = ScratchDir("results_io_incomplete");
  FixtureSpec spec;
  // Missing summary.json: mkpose run writes it last.
  WriteFixtureResults(root / "a", spec);
  fs::remove(root / "a" / "summary.json");
  EXPECT_NE(
      ErrorOf(root / "a").find("summary.json: missing: not a complete results folder"),
      std::string::npos)
      << ErrorOf(root / "a");
  // Named *.partial.
  WriteFixtureResults(root / "b.partial", spec);
  EXPECT_NE(ErrorOf(root / "b.partial").find("incomplete results folder"),
            std::string::npos);
  // Only DIR.partial exists.
  EXPECT_NE(ErrorOf(root / "b").find("only the incomplete"), std::string::npos)
      << ErrorOf(root / "b");
  // Missing joints.csv.
  WriteFixtureResults(root / "c", spec);
  fs::remove(root / "c" / "joints.csv");
  EXPECT_NE(ErrorOf(root / "c").find("joints.csv: missing"), std::string::npos);
  // Missing frames.csv: fine for compare (reference folders), not for report.
  WriteFixtureResults(root / "d", spec);
  fs::remove(root / "d" / "frames.csv");
  EXPECT_NE(ErrorOf(root / "d").find("frames.csv: missing"), std::string::npos);
  EXPECT_EQ(ErrorOf(root / "d", ResultsNeed::kTables), "");
  EXPECT_FALSE(IsCompleteResults(root / "a"));
  EXPECT_TRUE(IsCompleteResults(root / "d"));
  EXPECT_NE(ErrorOf(root / "nowhere").find("no such results folder"), std::string::npos);
}

TEST(ResultsIo, RefusesMalformedFiles) {
  fs::path root = ScratchDir("results_io_malformed");
  FixtureSpec spec;
  WriteFixtureResults(root / "a", spec);
  std::ofstream(root / "a" / "summary.json") << "{\"frame_sets\": 3,";
  EXPECT_NE(ErrorOf(root / "a").find("summary.json: line 1"), std::string::npos)
      << ErrorOf(root / "a");
  WriteFixtureResults(root / "b", spec);
  std::ofstream(root / "b" / "joints.csv", std::ios::app) << "Worker1,Head,0.1\n";
  EXPECT_NE(ErrorOf(root / "b").find("has 3 cells, the header 12"), std::string::npos)
      << ErrorOf(root / "b");
  WriteFixtureResults(root / "c", spec);
  std::ofstream(root / "c" / "joints.csv", std::ios::app)
      << "Worker1,Head,abc,0,0,0,1,,,,,\n";
  EXPECT_NE(ErrorOf(root / "c").find("column 'median_m': 'abc' is not a number"),
            std::string::npos)
      << ErrorOf(root / "c");
  WriteFixtureResults(root / "d", spec);
  std::ofstream(root / "d" / "config.yml", std::ios::app) << "garbage line\n";
  EXPECT_NE(ErrorOf(root / "d").find("config.yml: line"), std::string::npos);
  // frames.csv cut inside its header (no rows, no ms_total), or with a frame
  // set that is no number: refused, not read as a run without latencies.
  WriteFixtureResults(root / "e", spec);
  std::ofstream(root / "e" / "frames.csv") << "frame_set,time_s,time_spread_s,views,"
                                              "foreground_points,cloud_points,clusters,"
                                              "humans,subject,track,status,blob_po";
  EXPECT_NE(ErrorOf(root / "e").find("frames.csv: no column 'ms_total'"),
            std::string::npos)
      << ErrorOf(root / "e");
  WriteFixtureResults(root / "f", spec);
  {
    std::ifstream in(root / "f" / "frames.csv");
    std::string header, first, rest((std::istreambuf_iterator<char>(in)), {});
    std::istringstream lines(rest);
    std::getline(lines, header);
    std::getline(lines, first);
    std::string tail((std::istreambuf_iterator<char>(lines)), {});
    in.close();
    std::ofstream(root / "f" / "frames.csv")
        << header << "\n"
        << "zz" << first.substr(first.find(',')) << "\n"
        << tail;
  }
  EXPECT_NE(ErrorOf(root / "f").find("line 2 column 'frame_set': 'zz' is not a number"),
            std::string::npos)
      << ErrorOf(root / "f");
  // A figure that is text is a damaged summary.json, not "not evaluated".
  WriteFixtureResults(root / "g", spec);
  const ResultsFolder g = ReadResultsFolder(root / "g", ResultsNeed::kTables);
  ResultsFolder damaged = g;
  damaged.summary = ParseJson("{\"error_vicon_m\": {\"median\": \"abc\"}, \"fps\": null}",
                              root / "g" / "summary.json");
  try {
    damaged.Figure("error_vicon_m.median");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("\"error_vicon_m.median\" is text, not a number"),
        std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(std::isnan(damaged.Figure("fps")));  // null: not evaluated
  EXPECT_TRUE(std::isnan(damaged.Figure("no.such")));
  EXPECT_FALSE(std::isnan(g.Figure("error_vicon_m.median")));
}

}  // namespace
}  // namespace mkpose
