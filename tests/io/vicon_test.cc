#include "mkpose/io/vicon.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "mkpose/util/error.h"
#include "sequence_fixture.h"

namespace mkpose {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::FixtureJoint;
using testing::FixtureOptions;
using testing::FreshDir;
using ::testing::HasSubstr;
using testing::WriteFixtureSequence;

using testing::InputErrorOf;

TEST(SkeletonReader, InterpolatesWriterOutputInTheWorldFrame) {
  FixtureOptions o;
  o.kinects = 1;
  o.frames = 1;
  const auto seq = WriteFixtureSequence(FreshDir("vicon_rt"), o);
  SkeletonReader reader(seq.dir / "vicon" / "skeleton.csv", seq.info.subjects, seq.vicon);
  const double t1 = seq.vicon.first_frame_host_time, dt = 1 / seq.vicon.rate_hz;
  // Before the first frame: nothing visible.
  SkeletonSample s = reader.Sample(t1 - 0.001);
  EXPECT_FALSE(s.visible[0][kJHead]);
  // Between frames 3 and 4 (30 % of the way): motion is linear, so exact.
  for (double t : {t1, t1 + 2.3 * dt, t1 + 5 * dt, t1 + 7.77 * dt}) {
    s = reader.Sample(t);
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_TRUE(s.visible[0][j]) << j << " at " << t - t1;
      EXPECT_NEAR((s.position[0][j] - FixtureJoint(j, t)).norm(), 0, 1e-6) << j;
    }
  }
  // LElbow is unseen in frames 10..12: invisible from frame 9 + epsilon to 13 - epsilon.
  for (double f : {9.5, 10.0, 11.2, 12.0, 12.9}) {
    s = reader.Sample(t1 + (f - 1) * dt);
    EXPECT_FALSE(s.visible[0][kJLElbow]) << f;
    EXPECT_TRUE(s.visible[0][kJLWrist]) << f;
  }
  s = reader.Sample(t1 + 13.5 * dt);
  EXPECT_TRUE(s.visible[0][kJLElbow]);
  // The last frame exactly, then past the end.
  s = reader.Sample(t1 + (o.vicon_frames - 1) * dt);
  EXPECT_TRUE(s.visible[0][kJHead]);
  s = reader.Sample(t1 + (o.vicon_frames - 0.5) * dt);
  EXPECT_FALSE(s.visible[0][kJHead]);
  EXPECT_EQ(reader.frames_read(), o.vicon_frames);
  const ViconSummary summary =
      ScanSkeletonCsv(seq.dir / "vicon" / "skeleton.csv", seq.info.subjects, seq.vicon);
  EXPECT_EQ(summary.frames, o.vicon_frames);
  EXPECT_EQ(summary.joint_seen_frames[0][kJLElbow], o.vicon_frames - 3);
  EXPECT_EQ(summary.joint_seen_frames[0][kJHead], o.vicon_frames);
}

// A hand-written Nexus export: CRLF, columns in another order, an unknown
// subject and marker, trailing empty cells left out, various decimals,
// trailing blank lines, a second subject.
TEST(SkeletonReader, ReadsNexusVariants) {
  const fs::path dir = FreshDir("vicon_variants");
  const fs::path csv = dir / "skeleton.csv";
  std::ofstream(csv, std::ios::binary)
      << "Trajectories\r\n100\r\n"
         ",,Other:Head,,,Worker2:Neck,,,Worker1:RHand,,,Worker1:Head,,,Worker1:LFTHD\r\n"
         "Frame,Sub Frame,X,Y,Z,X,Y,Z,X,Y,Z,X,Y,Z,X,Y,Z\r\n"
         ",,mm,mm,mm,mm,mm,mm,mm,mm,mm,mm,mm,mm,mm,mm,mm\r\n"
         "1,0,1,2,3,10,20,30,100,200,300,1000,2000,3000,5,5,5\r\n"
         "2,0,1,2,3,10.5,20.25,30.125,,,,1100.0000,2100,3100.5\r\n"
         "3,0,1,2,3,,,,100,200,300\r\n"
         "\r\n\r\n";
  ViconCalibration cal;  // identity, 100 Hz
  cal.first_frame_host_time = 10.0;
  SkeletonReader reader(csv, {"Worker1", "Worker2"}, cal);
  EXPECT_TRUE(reader.HasJoint(0, kJHead));
  EXPECT_TRUE(reader.HasJoint(0, kJRHand));
  EXPECT_FALSE(reader.HasJoint(0, kJNeck));
  EXPECT_TRUE(reader.HasJoint(1, kJNeck));
  SkeletonSample s = reader.Sample(10.0);
  ASSERT_TRUE(s.visible[0][kJHead]);
  EXPECT_NEAR((s.position[0][kJHead] - Eigen::Vector3d(1, 2, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.position[0][kJRHand] - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.position[1][kJNeck] - Eigen::Vector3d(0.01, 0.02, 0.03)).norm(), 0,
              1e-12);
  s = reader.Sample(10.005);  // halfway between frames 1 and 2
  EXPECT_NEAR((s.position[0][kJHead] - Eigen::Vector3d(1.05, 2.05, 3.05025)).norm(), 0,
              1e-9);
  EXPECT_FALSE(s.visible[0][kJRHand]);  // empty in frame 2
  EXPECT_NEAR(s.position[1][kJNeck].z(), 0.0300625, 1e-9);
  s = reader.Sample(10.015);  // between 2 and 3: Head missing in frame 3
  EXPECT_FALSE(s.visible[0][kJHead]);
  EXPECT_FALSE(s.visible[1][kJNeck]);
  s = reader.Sample(10.02);
  EXPECT_TRUE(s.visible[0][kJRHand]);
  EXPECT_FALSE(s.visible[0][kJHead]);  // left out as trailing cells
  EXPECT_FALSE(reader.Sample(10.021).visible[0][kJRHand]);
  EXPECT_EQ(reader.frames_read(), 3);
}

// A row may end in an empty cell too many (a trailing comma), be shorter
// than the axes row when it ends a line (trailing empty cells left out), and
// the file's last row may lack its line end when it is whole.
TEST(SkeletonReader, RowWidthsAWriterMayUse) {
  const fs::path dir = FreshDir("vicon_widths");
  const fs::path csv = dir / "skeleton.csv";
  std::ofstream(csv, std::ios::binary)
      << "Trajectories\n100\n,,W:Head,,,W:Neck,,\nFrame,Sub Frame,X,Y,Z,X,Y,Z\n"
         ",,mm,mm,mm,mm,mm,mm\n1,0,1,2,3,4,5,6,\n2,0,1,2,3\n3,0,1,2,3,4,5,6";
  ViconCalibration cal;
  const ViconSummary v = ScanSkeletonCsv(csv, {"W"}, cal);
  EXPECT_EQ(v.frames, 3);
  EXPECT_EQ(v.joint_seen_frames[0][kJNeck], 2);
}

TEST(SkeletonReader, BadRowsNameFileAndLine) {
  const fs::path dir = FreshDir("vicon_bad");
  const fs::path csv = dir / "skeleton.csv";
  const std::string header =
      "Trajectories\n100\n,,W:Head,,\nFrame,Sub Frame,X,Y,Z\n,,mm,mm,mm\n";
  ViconCalibration cal;
  const struct {
    std::string body, expect;
  } cases[] = {
      {"1,0,1,2,3\n2,0,1,x,3\n", "line 7: column 4: 'x' is not a number"},
      {"1,0,1,2,3\n1,0,1,2,3\n", "line 7: frame 1 does not follow frame 1"},
      {"a,0,1,2,3\n", "line 6: frame number 'a'"},
      {"1,0,1,,3\n", "line 6: W:Head has only some"},
      {"1,0,1,2,3\n\n2,0,1,2,3\n", "line 8: data after the blank line 7"},
      // A decimal comma shifts every cell after it.
      {"1,0,1,2,3\n2,0,1,5,2,3\n", "line 7: has 6 cells, more than the 5"},
      // Cut short inside the last row.
      {"1,0,1,2,3\n2,0,1,2", "line 7: truncated: the last row has 4 of its 5 cells"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.expect);
    std::ofstream(csv, std::ios::binary) << header << c.body;
    EXPECT_THAT(InputErrorOf([&] { ScanSkeletonCsv(csv, {"W"}, cal); }),
                AllOf(HasSubstr(csv.string()), HasSubstr(c.expect)));
  }
  std::ofstream(csv, std::ios::binary) << "Trajectories\n120\n,,W:Head,,\n";
  EXPECT_THAT(InputErrorOf([&] { ScanSkeletonCsv(csv, {"W"}, cal); }),
              HasSubstr("line 2: rate 120 Hz differs"));
  std::ofstream(csv, std::ios::binary) << "Devices\n100\n";
  EXPECT_THAT(InputErrorOf([&] { ScanSkeletonCsv(csv, {"W"}, cal); }),
              HasSubstr("line 1: expected 'Trajectories'"));
  std::ofstream(csv, std::ios::binary) << "Trajectories\n100\n,,X:Head,,\n";
  EXPECT_THAT(InputErrorOf([&] { ScanSkeletonCsv(csv, {"W"}, cal); }),
              HasSubstr("no joint of the sequence's subjects"));
  std::ofstream(csv, std::ios::binary) << header << "1,0,1,2,3\n";
  EXPECT_THAT(InputErrorOf([&] {
                ScanSkeletonCsv(csv, {"W", "V"}, cal);
              }),
              HasSubstr("line 3: names row has no joint of subject 'V'"));
  EXPECT_THAT(InputErrorOf([&] { ScanSkeletonCsv(dir / "none.csv", {"W"}, cal); }),
              HasSubstr("not found"));
}

}  // namespace
}  // namespace mkpose
