// End-to-end: foreground-only sequences (issue 9), the other kind the paper
// published: merged clouds + Vicon, no images, so no optical-flow voting.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "mkpose/eval/json.h"
#include "mkpose/io/pcd.h"
#include "sequences.h"

namespace mkpose::testing {
namespace {

namespace fs = std::filesystem;

TEST(ForegroundOnly, ErrorsCloseToTheRawRunOfTheSameScenarioAndSeed) {
  const fs::path raw_seq = SyntheticSequence("tpose", 3.0, 1, false);
  const fs::path fg_seq = SyntheticSequence("tpose", 3.0, 1, true);
  // The raw run without MVS is the like-for-like baseline: the same graph kind.
  const fs::path raw = RunPipeline(raw_seq, "fg_cmp_raw", {"mvs.enabled=false"});
  const fs::path fg = RunPipeline(fg_seq, "fg_cmp_fg");
  const Json rs = ReadJsonFile(raw / "summary.json"), fs_ = ReadJsonFile(fg / "summary.json");
  EXPECT_EQ(fs_["kind"].AsString(), "foreground");
  EXPECT_FALSE(fs_["mvs_available"].AsBool());
  EXPECT_TRUE(fs_["graph"].is_null());
  EXPECT_TRUE(fs_["labels"].is_null());
  ASSERT_GT(fs_["frame_sets_with_posture"].AsNumber(), 0.8 * fs_["frame_sets"].AsNumber());
  // Issue 9: per-joint errors close to the raw run's (within 2 cm median).
  const double raw_median = rs["error_truth_m"]["median"].AsNumber();
  const double fg_median = fs_["error_truth_m"]["median"].AsNumber();
  EXPECT_NEAR(fg_median, raw_median, 0.02);
  for (const auto& [joint, v] : fs_["per_joint_vicon_m"].items()) {
    const double r = rs["per_joint_vicon_m"][joint]["median"].AsNumber();
    EXPECT_NEAR(v["median"].AsNumber(), r, 0.05) << joint;
  }
  // report.md explains the missing MVS tables instead of leaving blanks.
  const std::string report = ReadFile(fg / "report.md");
  EXPECT_NE(report.find("not available for this kind of sequence"), std::string::npos) << report;
  EXPECT_FALSE(fs::exists(fg / "graph.csv"));
  EXPECT_FALSE(fs::exists(fg / "segments.csv"));
}

// A copy of a foreground-only sequence, for corrupting.
fs::path CopySequence(const fs::path& from, const std::string& name) {
  const fs::path to = fs::path(MKPOSE_TEST_DATA_DIR) / "corrupt" / name;
  fs::remove_all(to);
  fs::create_directories(to.parent_path());
  fs::copy(from, to, fs::copy_options::recursive);
  return to;
}

std::vector<fs::path> Clouds(const fs::path& seq) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(seq / "foreground")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ForegroundOnly, TruncatedCloudIsRefusedByName) {
  const fs::path seq = CopySequence(SyntheticSequence("tpose", 1.0, 1, true), "truncated");
  const fs::path victim = Clouds(seq)[5];
  fs::resize_file(victim, fs::file_size(victim) / 2);
  const fs::path out = fs::path(MKPOSE_TEST_DATA_DIR) / "corrupt" / "truncated_run";
  fs::remove_all(out);
  std::string text;
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet", &text), 1);
  EXPECT_NE(text.find(victim.filename().string()), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
}

// FORMAT.md: view is the Kinect index. One that is not one of the sequence's
// Kinects is refused by run as by info, naming the cloud.
TEST(ForegroundOnly, AViewThatIsNoKinectIsRefusedByName) {
  const fs::path seq = CopySequence(SyntheticSequence("tpose", 1.0, 1, true), "bad_view");
  const fs::path victim = Clouds(seq)[4];
  ForegroundCloud cloud = ReadForegroundPcd(victim);
  ASSERT_FALSE(cloud.view.empty());
  cloud.view[0] = 7;
  WriteForegroundPcd(victim, cloud);
  const fs::path out = fs::path(MKPOSE_TEST_DATA_DIR) / "corrupt" / "bad_view_run";
  fs::remove_all(out);
  std::string text;
  EXPECT_EQ(
      RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet", &text), 1);
  EXPECT_NE(text.find(victim.filename().string() +
                      ": has view 7 but the sequence has 4 Kinects"),
            std::string::npos)
      << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunMkpose("info " + seq.string(), &text), 1);
  EXPECT_NE(text.find("has view 7"), std::string::npos) << text;
}

TEST(ForegroundOnly, NanPointsAreSkippedAndCounted) {
  const fs::path seq = CopySequence(SyntheticSequence("tpose", 1.0, 1, true), "nan_points");
  const fs::path victim = Clouds(seq)[3];
  ForegroundCloud cloud = ReadForegroundPcd(victim);
  const size_t before = cloud.xyz.size();
  for (int i = 0; i < 7; ++i) {
    cloud.xyz.emplace_back(NAN, 0.f, 1.f);
    cloud.rgb.push_back(0);
    cloud.view.push_back(0);
  }
  WriteForegroundPcd(victim, cloud);
  const fs::path out = fs::path(MKPOSE_TEST_DATA_DIR) / "corrupt" / "nan_run";
  fs::remove_all(out);
  std::string text;
  ASSERT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet", &text), 0)
      << text;
  EXPECT_NE(text.find("7 points with non-finite coordinates skipped"), std::string::npos) << text;
  EXPECT_EQ(ReadJsonFile(out / "summary.json")["foreground_points_dropped"].AsNumber(), 7);
  EXPECT_EQ(ReadForegroundPcd(victim).xyz.size(), before);
}

TEST(ForegroundOnly, WrongFieldsAreRefused) {
  const fs::path seq = CopySequence(SyntheticSequence("tpose", 1.0, 1, true), "wrong_fields");
  const fs::path victim = Clouds(seq)[2];
  std::ofstream(victim, std::ios::binary)
      << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
         "TYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\n"
         "DATA ascii\n0 0 1\n";
  const fs::path out = fs::path(MKPOSE_TEST_DATA_DIR) / "corrupt" / "fields_run";
  fs::remove_all(out);
  std::string text;
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet", &text), 1);
  EXPECT_NE(text.find(victim.filename().string()), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace mkpose::testing
