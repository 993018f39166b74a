// Sequences written by another program that follows FORMAT.md to the letter
// (tests/conformance/writer.py, written from the format page alone, sharing no
// code with mkpose's readers or generator), in the variations the page
// allows: `mkpose info` validates each, `mkpose run` finds the person and
// puts its hands, feet and joints where the Vicon has them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "mkpose/eval/json.h"
#include "sequences.h"

namespace mkpose::testing {
namespace {

namespace fs = std::filesystem;

struct Variant {
  const char* name;
  const char* writer_args;
  bool truth;
  // The writer's Vicon starts 0.2 s after the person appears and ends 0.6 s
  // early (--vicon-span partial), or leaves a fifth of its cells empty
  // (--drop 0.2): summary.json counts what it did not evaluate.
  bool vicon_partial = false;
  bool vicon_gaps = false;
  // sequence.yml's subjects (the writer's --subjects), each checked on its own.
  std::vector<std::string> subjects = {"Worker1"};
};
void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }

// Writes the variant's sequence (Debian's python3, where python3-numpy is);
// the sequence is removed again by the test, it is a few hundred MB.
fs::path WriteVariant(const Variant& v) {
  const fs::path dir = fs::path(MKPOSE_TEST_DATA_DIR) / "conformance" / v.name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  const std::string cmd = std::string("/usr/bin/python3 ") + MKPOSE_SOURCE_DIR +
                          "/tests/conformance/writer.py " + dir.string() + " " +
                          v.writer_args + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return dir;
}

class Conformance : public ::testing::TestWithParam<Variant> {};

TEST_P(Conformance, InfoAndRunReadTheSequence) {
  const Variant& v = GetParam();
  const fs::path seq = WriteVariant(v);
  ASSERT_TRUE(fs::exists(seq / "sequence.yml"));
  const fs::path out = seq.string() + "_results";
  fs::remove_all(out);
  std::string text;
  EXPECT_EQ(RunMkpose("info " + seq.string(), &text), 0) << text;
  ASSERT_EQ(
      RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet --threads 1",
                &text),
      0)
      << text;
  fs::remove_all(seq);

  // The people stand from 1.2 s of the 2.6 s on: about 40 of the 78 frame
  // sets (fewer where the variant drops frames); each must be tracked, as
  // itself, in most.
  const auto frames = ReadCsv(out / "frames.csv");
  const int status = Column(frames[0], "status"),
            frame_subject = Column(frames[0], "subject");
  for (const std::string& name : v.subjects) {
    int tracked = 0;
    for (size_t r = 1; r < frames.size(); ++r)
      tracked += frames[r][status] == "tracked" && frames[r][frame_subject] == name;
    EXPECT_GE(tracked, 25) << v.name << " " << name;
  }

  // Each subject's hands, feet and all joints within 10 cm of its Vicon at
  // the median (the markers are half a segment width off the bone, 3.5 cm at
  // the hands): a wrong unit, axis, transform, left/right or subject is
  // metres off (two people stand 1.5 m apart).
  const auto joints = ReadCsv(out / "joints.csv");
  const int subject = Column(joints[0], "subject"), joint = Column(joints[0], "joint"),
            median = Column(joints[0], "median_m"),
            truth_median = Column(joints[0], "truth_median_m");
  int checked = 0;
  for (size_t r = 1; r < joints.size(); ++r) {
    if (std::find(v.subjects.begin(), v.subjects.end(), joints[r][subject]) ==
        v.subjects.end())
      continue;
    const std::string& j = joints[r][joint];
    if (j != "LHand" && j != "RHand" && j != "LFoot" && j != "RFoot" && j != "All")
      continue;
    ASSERT_FALSE(joints[r][median].empty()) << v.name << " " << j;
    EXPECT_LT(std::stod(joints[r][median]), 0.10) << v.name << " " << j;
    if (v.truth) {
      ASSERT_FALSE(joints[r][truth_median].empty()) << v.name << " " << j;
      EXPECT_LT(std::stod(joints[r][truth_median]), 0.05) << v.name << " " << j;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 5 * static_cast<int>(v.subjects.size())) << v.name;

  const Json missing = ReadJsonFile(out / "summary.json")["vicon_not_evaluated"];
  const double frame_sets = missing["frame_sets"].AsNumber(),
               samples = missing["joint_samples"].AsNumber();
  if (v.vicon_partial) {
    EXPECT_GE(frame_sets, 10) << v.name;  // 0.8 s of the 1.4 s at 30 Hz, less start-up
  } else {
    EXPECT_EQ(frame_sets, 0) << v.name;
  }
  if (v.vicon_partial || v.vicon_gaps) {
    EXPECT_GT(samples, 0) << v.name;
  } else {
    EXPECT_EQ(samples, 0) << v.name;
  }
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(
    FormatVariants, Conformance,
    ::testing::Values(
        // Quoted strings, keys and matrix keys in another order, \r\n YAML; a
        // Nexus CSV with \r\n, trailing blank lines, 9 decimals, a short names
        // row, joints in another order among marker and other-subject
        // columns, 20% of the cells empty; accelerometer dumps in INDEX.txt,
        // an unknown folder and file; truth labels and joints.
        Variant{"yaml_nexus_truth",
                "--quoted --shuffle --yaml-crlf --crlf --blank-tail 3 --decimals 9 "
                "--names-short --shuffle-cols --other-subject --drop 0.2 --accel "
                "--extra-folder --truth",
                true, false, true},
        // Packed depth, RGB colour, single-quoted strings and block lists,
        // dropped depth and colour frames, device clocks that wrap, the 8
        // invalid right columns, equal host times (across Kinects, colour and
        // depth, two depth frames of one Kinect), a Vicon covering part of the
        // sequence.
        Variant{"packed_rgb_times",
                "--depth raw11_packed --color rgb24 --squote --block-lists --gaps --wrap "
                "--invalid-cols --equal-times --vicon-span partial",
                false, true, false},
        // Foreground-only: PCL binary_compressed PCDs with padding fields and
        // a uint8 view, empty clouds before the person appears.
        Variant{"foreground_u1",
                "--foreground U1 --pcd-padded --pcd-compressed --fg-empty", false},
        // Two people (1.5 m apart, the second turned 90 degrees) named Alice
        // and P_02 with P_02's columns first in both CSVs, three Kinects,
        // 320x240 packed depth and labels, 1280x1024 Bayer colour (the
        // Kinect's high-resolution mode), CRLF CSVs and keys in another order.
        Variant{
            "two_people_3k_sizes",
            "--truth --persons 2 --kinects 3 --depth-size 320x240 --depth raw11_packed "
            "--color-size 1280x1024 --subjects Alice,P_02 --csv-subject-order 1,0 --crlf "
            "--shuffle",
            true,
            false,
            false,
            {"Alice", "P_02"}},
        // Foreground-only: binary PCDs with a float view.
        Variant{"foreground_f4", "--foreground F4", false}),
    [](const ::testing::TestParamInfo<Variant>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace mkpose::testing
