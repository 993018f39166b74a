#include "mkpose/io/recording.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "mkpose/geometry/body.h"
#include "mkpose/io/kinect.h"
#include "mkpose/io/pnm.h"
#include "mkpose/io/vicon.h"
#include "mkpose/util/error.h"
#include "sequence_fixture.h"

namespace mkpose {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::FixtureOptions;
using testing::FixtureSequence;
using testing::FreshDir;
using ::testing::HasSubstr;
using testing::WriteFixtureSequence;

using testing::InputErrorOf;

std::vector<std::string> ReadLines(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  return lines;
}
void WriteLines(const fs::path& f, const std::vector<std::string>& lines) {
  std::ofstream out(f);
  for (const auto& l : lines) out << l << '\n';
}

TEST(FrameFileName, FormatAndParse) {
  const std::string name =
      FormatFrameFileName('d', 1400000000.123456, 4294967295u, "pgm");
  EXPECT_EQ(name, "d-1400000000.123456-4294967295.pgm");
  FrameFileName f;
  ASSERT_TRUE(ParseFrameFileName(name, &f));
  EXPECT_EQ(f.kind, 'd');
  EXPECT_NEAR(f.host_time, 1400000000.123456, 1e-6);
  EXPECT_EQ(f.dev_ts, 4294967295u);
  EXPECT_EQ(f.file_name, name);
  // fakenect's own names, any extension.
  ASSERT_TRUE(ParseFrameFileName("a-1294113581.390628-1010369728.dump", &f));
  EXPECT_EQ(f.kind, 'a');
  ASSERT_TRUE(ParseFrameFileName("r-1294113581-0.ppm", &f));
  for (const char* bad : {"", "d-.pgm", "d-1.0-.pgm", "d-1.0-5", "d-1.0-5.",
                          "dd-1.0-5.pgm", "d-1.0-4294967296.pgm", "d-1e9-5.pgm",
                          "d--1.0-5.pgm", "d-1.0-5.p/m", "INDEX.txt", "d-1.0-5.pgm "})
    EXPECT_FALSE(ParseFrameFileName(bad, &f)) << bad;
  EXPECT_EQ(LabelFileName("d-1400000000.123456-99.raw"), "l-1400000000.123456-99.pgm");
}

TEST(DeviceClock, UnwrapsTheUint32AndToleratesInterleavedStreams) {
  DeviceClock clock;
  const uint32_t start = 4294967295u - 30000000u;  // 0.5 s before the wrap
  EXPECT_DOUBLE_EQ(clock.Seconds(start), 0.0);
  EXPECT_NEAR(clock.Seconds(start + 2000000u), 2e6 / 60e6, 1e-12);
  // A colour frame timestamped slightly before the previous depth frame.
  EXPECT_NEAR(clock.Seconds(start + 1900000u), 1.9e6 / 60e6, 1e-12);
  // Across the wrap: 1 s after the start.
  EXPECT_NEAR(clock.Seconds(start + 60000000u), 1.0, 1e-12);  // wrapped uint32 sum
  // Two whole wraps later, in steps of 10 s (600e6 ticks).
  double s = 1.0;
  uint32_t ts = start + 60000000u;
  for (int i = 0; i < 15; ++i) {
    ts += 600000000u;
    s += 10;
    EXPECT_NEAR(clock.Seconds(ts), s, 1e-9);
  }
  EXPECT_GT(s, 2 * 71.58);
}

TEST(FrameSetReader, AssemblesSetsNearestInTime) {
  FixtureOptions o;
  o.kinects = 3;
  o.frames = 5;
  const FixtureSequence seq = WriteFixtureSequence(FreshDir("fsr_basic"), o);
  FrameSetReaderOptions ro;
  ro.read_truth_labels = true;
  FrameSetReader reader(seq.dir, seq.info, ro);
  FrameSet set;
  const DepthLut lut(seq.calibrations[0].depth);
  for (int i = 0; i < o.frames; ++i) {
    ASSERT_TRUE(reader.Next(&set)) << i;
    EXPECT_EQ(set.index, i);
    ASSERT_EQ(set.views.size(), 3u);
    double mean = 0;
    for (int k = 0; k < 3; ++k) {
      const KinectFrame& v = set.views[k];
      EXPECT_EQ(v.kinect, k);
      ASSERT_TRUE(v.has_depth);
      EXPECT_NEAR(v.depth_host_time, seq.depth_times[k][i], 1e-6);
      EXPECT_NEAR(v.depth_device_s, i * o.period_s, 1e-6);
      mean += seq.depth_times[k][i] / 3;
      ASSERT_EQ(v.raw_depth.width, o.width);
      EXPECT_NEAR(lut(v.raw_depth.at(10, 10)), o.plane_depth_m, 0.01);
      EXPECT_EQ(v.raw_depth.at(o.width - 1, 10), kRawDepthInvalid);
      ASSERT_TRUE(v.has_color);
      EXPECT_NEAR(v.color_host_time, seq.depth_times[k][i] + o.color_lag_s, 1e-6);
      ASSERT_EQ(v.color.channels, 1);
      const ImageU8 rgb = DemosaicGrbg(v.color);
      EXPECT_NEAR(rgb.at(10, 10, 0), 50 + 10 * k, 1);
      EXPECT_NEAR(rgb.at(10, 10, 2), 200, 1);
      ASSERT_EQ(v.truth_labels.width, o.width);
      EXPECT_EQ(v.truth_labels.at(0, o.height / 2), LabelOf(0, 1));
    }
    EXPECT_NEAR(set.host_time, mean, 1e-6);
    EXPECT_NEAR(set.time_spread_s, 2 * o.kinect_phase_s, 1e-6);
  }
  EXPECT_FALSE(reader.Next(&set));
}

TEST(FrameSetReader, GapAndEarlyEndLeaveAKinectOut) {
  FixtureOptions o;
  o.kinects = 2;
  o.frames = 5;
  o.color_encoding = ColorEncoding::kRgb24;
  o.depth_encoding = DepthEncoding::kRaw11Packed;
  const FixtureSequence seq = WriteFixtureSequence(FreshDir("fsr_gap"), o);
  // Kinect 1 drops depth frame 2 and stops after frame 3.
  const fs::path index = seq.dir / "kinect1" / "INDEX.txt";
  std::vector<std::string> kept;
  int depth_seen = 0;
  for (const std::string& l : ReadLines(index)) {
    if (l[0] == 'd') {
      const int i = depth_seen++;
      if (i == 2 || i > 3) continue;
    }
    kept.push_back(l);
  }
  WriteLines(index, kept);
  FrameSetReader reader(seq.dir, seq.info, FrameSetReaderOptions());
  FrameSet set;
  const bool expect_k1[5] = {true, true, false, true, false};
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(reader.Next(&set)) << i;
    EXPECT_TRUE(set.views[0].has_depth);
    EXPECT_EQ(set.views[1].has_depth, expect_k1[i]) << i;
    EXPECT_EQ(set.views[0].color.channels, 3);
    if (!expect_k1[i]) {
      EXPECT_FALSE(set.views[1].has_color);
      EXPECT_NEAR(set.host_time, seq.depth_times[0][i], 1e-6);
      EXPECT_EQ(set.time_spread_s, 0);
    }
  }
  EXPECT_FALSE(reader.Next(&set));
}

// FORMAT.md allows two equal host times in one Kinect ("INDEX order
// stands"). Kinect 0's second depth frame at its first one's time falls in
// the first set's window, so it makes a set of its own whose mean (its own
// time) is earlier than the first set's mean; set times must still not
// decrease, since the Vicon is sampled at them in order.
TEST(FrameSetReader, EqualHostTimesInOneKinectKeepSetTimesInOrder) {
  FixtureOptions o;
  o.kinects = 3;
  o.frames = 4;
  o.truth = false;
  const FixtureSequence seq = WriteFixtureSequence(FreshDir("fsr_equal_times"), o);
  const fs::path dir = seq.dir / "kinect0", index = dir / "INDEX.txt";
  std::vector<std::string> lines = ReadLines(index);
  std::vector<size_t> depth_lines;
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i][0] == 'd') depth_lines.push_back(i);
  ASSERT_GE(depth_lines.size(), 2u);
  FrameFileName first, second;
  ASSERT_TRUE(ParseFrameFileName(lines[depth_lines[0]], &first));
  ASSERT_TRUE(ParseFrameFileName(lines[depth_lines[1]], &second));
  const std::string renamed =
      FormatFrameFileName('d', first.host_time, second.dev_ts, "pgm");
  fs::rename(dir / lines[depth_lines[1]], dir / renamed);
  // Listed right after the first frame, its time's place in capture order.
  lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(depth_lines[1]));
  lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(depth_lines[0]) + 1, renamed);
  WriteLines(index, lines);

  FrameSetReader reader(seq.dir, seq.info, FrameSetReaderOptions());
  SkeletonReader vicon(seq.dir / "vicon" / "skeleton.csv", seq.info.subjects, seq.vicon);
  FrameSet set;
  std::vector<double> times;
  int kinect0_frames = 0;
  while (reader.Next(&set)) {
    if (!times.empty()) {
      EXPECT_GE(set.host_time, times.back()) << "set " << set.index;
    }
    times.push_back(set.host_time);
    EXPECT_NO_THROW(vicon.Sample(set.host_time)) << "set " << set.index;
    kinect0_frames += set.views[0].has_depth;
  }
  EXPECT_EQ(kinect0_frames, o.frames);  // every frame still read, once
  // The lone second frame takes the first set's time, not its own earlier one.
  ASSERT_GE(times.size(), 2u);
  const double first_mean =
      (seq.depth_times[0][0] + seq.depth_times[1][0] + seq.depth_times[2][0]) / 3;
  EXPECT_NEAR(times[0], first_mean, 1e-6);
  EXPECT_NEAR(times[1], first_mean, 1e-6);
}

// FORMAT.md's labels are 0 or 16 * subject_index + segment (1..15). A label
// of no segment (16: subject 1's segment 0) or of a subject the sequence does
// not list (200 with one subject) is refused, naming the image and the pixel.
TEST(FrameSetReader, TruthLabelsOutsideTheSubjectsAreRefused) {
  FixtureOptions o;
  o.kinects = 1;
  o.frames = 2;
  const FixtureSequence seq = WriteFixtureSequence(FreshDir("fsr_bad_labels"), o);
  ASSERT_EQ(seq.info.subjects.size(), 1u);
  std::vector<fs::path> labels;
  for (const auto& e : fs::directory_iterator(seq.dir / "truth" / "kinect0"))
    labels.push_back(e.path());
  std::sort(labels.begin(), labels.end());
  ASSERT_EQ(labels.size(), 2u);
  FrameSetReaderOptions ro;
  ro.read_truth_labels = true;
  for (const uint8_t bad : {uint8_t{16}, uint8_t{200}}) {
    ImageU8 image = ReadPgm8(labels[1], o.width, o.height);
    const uint8_t good = image.at(3, 2);
    image.at(3, 2) = bad;
    WritePgm8(labels[1], image);
    FrameSetReader reader(seq.dir, seq.info, ro);
    FrameSet set;
    ASSERT_TRUE(reader.Next(&set));
    EXPECT_THAT(InputErrorOf([&] { reader.Next(&set); }),
                AllOf(HasSubstr(labels[1].string()),
                      HasSubstr("pixel (3, 2) has label " + std::to_string(bad))));
    EXPECT_THAT(InputErrorOf([&] { ScanRecording(seq.dir, seq.info, 0, false, true); }),
                HasSubstr(labels[1].string()));
    image.at(3, 2) = good;
    WritePgm8(labels[1], image);
  }
}

TEST(FrameSetReader, DeviceClockWrapsInsideARecording) {
  FixtureOptions o;
  o.kinects = 1;
  o.frames = 6;
  o.first_dev_ts = 4294967295u - 3000000u;  // wraps after 0.05 s
  const FixtureSequence seq = WriteFixtureSequence(FreshDir("fsr_wrap"), o);
  FrameSetReader reader(seq.dir, seq.info, FrameSetReaderOptions());
  FrameSet set;
  for (int i = 0; i < o.frames; ++i) {
    ASSERT_TRUE(reader.Next(&set));
    EXPECT_NEAR(set.views[0].depth_device_s, i * o.period_s, 1e-6) << i;
  }
}

TEST(FrameSetReader, BadIndexNamesTheFileAndLine) {
  FixtureOptions o;
  o.kinects = 1;
  o.frames = 3;
  o.truth = false;
  const FixtureSequence seq = WriteFixtureSequence(FreshDir("fsr_bad"), o);
  const fs::path index = seq.dir / "kinect0" / "INDEX.txt";
  const std::vector<std::string> lines = ReadLines(index);
  auto read_all = [&] {
    FrameSetReader reader(seq.dir, seq.info, FrameSetReaderOptions());
    FrameSet set;
    while (reader.Next(&set)) {
    }
  };
  read_all();  // the fixture itself is fine
  // A missing file on line 2.
  std::vector<std::string> missing = lines;
  missing.insert(missing.begin() + 1, "d-1400000000.010000-5.pgm");
  WriteLines(index, missing);
  EXPECT_THAT(InputErrorOf(read_all),
              AllOf(HasSubstr(index.string()), HasSubstr("line 2"), HasSubstr("not in")));
  // Out of time order: swap the first depth line with the first colour line.
  std::vector<std::string> swapped = lines;
  size_t color = 0;
  while (swapped[color][0] != 'b') ++color;
  std::swap(swapped[0], swapped[color]);
  WriteLines(index, swapped);
  EXPECT_THAT(
      InputErrorOf(read_all),
      AllOf(HasSubstr(index.string()), HasSubstr("line " + std::to_string(color + 1)),
            HasSubstr("earlier")));
  // Not a frame name.
  std::vector<std::string> garbage = lines;
  garbage.push_back("garbage");
  WriteLines(index, garbage);
  EXPECT_THAT(InputErrorOf(read_all),
              AllOf(HasSubstr(index.string()),
                    HasSubstr("line " + std::to_string(lines.size() + 1))));
  // A NUL byte in a name is shown, not the end of the message.
  std::vector<std::string> nul = lines;
  nul.push_back(
      std::string("d-1400000000.9\0"
                  "00000-5.pgm",
                  26));
  WriteLines(index, nul);
  EXPECT_THAT(InputErrorOf(read_all),
              HasSubstr("'d-1400000000.9\\x0000000-5.pgm' is not a <kind>-<host_time>"));
  // A truncated depth image.
  WriteLines(index, lines);
  fs::resize_file(seq.dir / "kinect0" / lines[0], 100);
  EXPECT_THAT(InputErrorOf(read_all), AllOf(HasSubstr(lines[0]), HasSubstr("truncated")));
  // A missing INDEX.txt.
  fs::remove(index);
  EXPECT_THAT(InputErrorOf(read_all),
              AllOf(HasSubstr(index.string()), HasSubstr("not found")));
}

TEST(FrameSetReader, OptionsAreChecked) {
  FrameSetReaderOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.max_offset_s = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, HasSubstr("max_offset_s"));
}

}  // namespace
}  // namespace mkpose
