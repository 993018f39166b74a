// The generator end to end: determinism, atomic output, the files FORMAT.md
// lists, and `mkpose info` on every scenario and encoding.
#include "scratch.h"
#include "mkpose/synth/synth.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "mkpose/io/kinect.h"
#include "mkpose/io/pcd.h"
#include "mkpose/io/pnm.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/vicon.h"
#include "mkpose/util/error.h"
#include "mkpose/util/log.h"
#include "mkpose/util/options.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace {

fs::path Scratch(const std::string& name) {
  const fs::path p = mkpose::testing::SynthScratch() / name;
  fs::create_directories(p.parent_path());
  return p;
}

std::string ReadAll(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::map<std::string, std::string> ReadTree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      out[fs::relative(e.path(), dir).string()] = ReadAll(e.path());
  return out;
}

SynthOptions Short(const std::string& scenario, double seconds) {
  SetQuiet(true);
  SynthOptions o;
  o.scenario = scenario;
  o.seconds = seconds;
  return o;
}

TEST(WriteSequence, SameSeedGivesByteIdenticalFiles) {
  SynthOptions o = Short("wave", 0.3);
  o.seed = 7;
  const fs::path a = Scratch("det_a"), b = Scratch("det_b");
  WriteSequence(o, a);
  WriteSequence(o, b);
  const auto ta = ReadTree(a), tb = ReadTree(b);
  ASSERT_GT(ta.size(), 30u);
  ASSERT_EQ(ta.size(), tb.size());
  for (const auto& [name, bytes] : ta) {
    ASSERT_TRUE(tb.count(name)) << name;
    EXPECT_TRUE(bytes == tb.at(name)) << name << " differs";
  }
  // A different seed changes the noise (and the timing).
  o.seed = 8;
  const fs::path c = Scratch("det_c");
  WriteSequence(o, c);
  EXPECT_NE(ReadAll(a / "vicon" / "skeleton.csv"), ReadAll(c / "vicon" / "skeleton.csv"));
}

TEST(WriteSequence, LayoutAsFormatMd) {
  const fs::path out = Scratch("layout");
  const SynthSummary s = WriteSequence(Short("tpose", 0.4), out);
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
  const SequenceInfo info = ReadSequenceInfo(out / "sequence.yml");
  EXPECT_EQ(info.kinects, 4);
  EXPECT_TRUE(info.synthetic);
  ASSERT_EQ(info.subjects.size(), 1u);
  EXPECT_EQ(info.subjects[0], "Worker1");
  // 30 Hz for 0.4 s: 12 frames per stream (give or take the start offset).
  EXPECT_GE(s.frame_sets, 11);
  EXPECT_LE(s.frame_sets, 13);
  for (int k = 0; k < 4; ++k) {
    const fs::path dir = out / ("kinect" + std::to_string(k));
    const KinectCalibration c = ReadKinectCalibration(
        out / "calibration" / ("kinect" + std::to_string(k) + ".yml"), info);
    EXPECT_NEAR(c.ir.K(0, 0), 580, 20);
    EXPECT_NEAR(c.rgb.K(0, 0), 525, 20);
    EXPECT_NEAR(c.rgb_from_ir.translation().norm(), 0.025, 0.005);
    EXPECT_GT(c.rms_world, 0.5);
    EXPECT_LT(c.rms_world, 2.0);
    // INDEX.txt: every file, in time order, depth and colour interleaved.
    std::ifstream index(dir / "INDEX.txt");
    std::string line;
    double last = 0;
    int depth = 0, color = 0, accel = 0;
    while (std::getline(index, line)) {
      FrameFileName f;
      ASSERT_TRUE(ParseFrameFileName(line, &f)) << line;
      EXPECT_GE(f.host_time, last);
      last = f.host_time;
      EXPECT_TRUE(fs::exists(dir / line)) << line;
      if (f.kind == 'd') {
        ++depth;
        EXPECT_TRUE(fs::exists(out / "truth" / ("kinect" + std::to_string(k)) /
                               FormatFrameFileName('l', f.host_time, f.dev_ts, "pgm")));
      }
      if (f.kind == 'b') ++color;
      if (f.kind == 'a') {
        ++accel;
        EXPECT_EQ(fs::file_size(dir / line), 12u);
      }
    }
    EXPECT_GE(depth, 11);
    EXPECT_GE(color, 11);
    EXPECT_EQ(accel, depth);  // fakenect's tilt state, one per depth frame
  }
  EXPECT_TRUE(fs::exists(out / "calibration" / "vicon.yml"));
  EXPECT_TRUE(fs::exists(out / "truth" / "joints.csv"));
}

TEST(WriteSequence, RefusesToOverwriteOtherFolders) {
  const fs::path out = Scratch("not_ours");
  fs::remove_all(out);
  fs::create_directories(out);
  { std::ofstream(out / "precious.txt") << "keep me"; }
  EXPECT_THROW(WriteSequence(Short("tpose", 0.1), out), InputError);
  EXPECT_TRUE(fs::exists(out / "precious.txt"));
  // A trailing slash names the same folder.
  const fs::path slash = Scratch("slash");
  WriteSequence(Short("tpose", 0.1), slash.string() + "/");
  EXPECT_TRUE(fs::exists(slash / "sequence.yml"));
  EXPECT_FALSE(fs::exists(slash / ".partial"));
  // A previous synthetic sequence is replaced.
  const fs::path ours = Scratch("ours");
  WriteSequence(Short("tpose", 0.1), ours);
  { std::ofstream(ours / "stale.txt") << "old"; }
  WriteSequence(Short("tpose", 0.1), ours);
  EXPECT_FALSE(fs::exists(ours / "stale.txt"));
}

TEST(WriteSequence, BadOptionsAreOptionErrors) {
  SynthOptions o = Short("no_such_scenario", 0.1);
  EXPECT_THROW(WriteSequence(o, Scratch("bad")), OptionError);
  o = Short("tpose", -1);
  EXPECT_THROW(WriteSequence(o, Scratch("bad")), OptionError);
  o = Short("tpose", 0.1);
  o.depth_encoding = "png";
  EXPECT_THROW(WriteSequence(o, Scratch("bad")), OptionError);
  OptionRegistry r;
  o = SynthOptions();
  o.Register(&r, "synth");
  EXPECT_THROW(r.Set("synth.no_such_option", "1"), OptionError);
  r.Set("synth.kinect.depth_noise_raw", "-1");
  EXPECT_THROW(r.CheckAll(), OptionError);
}

TEST(WriteSequence, DeviceClocksWrapAsUint32) {
  // With the clocks starting anywhere in uint32, some seed wraps within a
  // minute; the timestamps then step by about 2e6 ticks modulo 2^32.
  SynthOptions o = Short("tpose", 0.2);
  SequenceGenerator gen(o);
  for (int k = 0; k < gen.num_kinects(); ++k) {
    const auto& d = gen.Frames(k, false);
    for (size_t i = 1; i < d.size(); ++i) {
      const uint32_t step = d[i].dev_ts - d[i - 1].dev_ts;  // modulo 2^32
      EXPECT_NEAR(step, 2e6, 0.4e6);
      EXPECT_NEAR(d[i].host_time - d[i - 1].host_time, 1 / 30.0, 0.0075);
    }
  }
}

TEST(WriteSequence, DeviceClockWrapIsReadBackByIo) {
  SynthOptions o = Short("tpose", 0.3);
  o.kinect.device_clock_wrap_ms = 100;
  const fs::path out = Scratch("wrap");
  const SynthSummary s = WriteSequence(o, out);
  EXPECT_EQ(s.device_clock_wraps, 4);
  const SequenceInfo info = ReadSequenceInfo(out / "sequence.yml");
  FrameSetReaderOptions ro;
  FrameSetReader reader(out, info, ro);
  FrameSet set;
  std::array<double, 4> last{};
  last.fill(-1);
  int sets = 0;
  while (reader.Next(&set)) {
    ++sets;
    for (const KinectFrame& f : set.views) {
      if (!f.has_depth) continue;
      // Unwrapped device time follows host time across the wrap.
      EXPECT_GT(f.depth_device_s, last[f.kinect]);
      if (last[f.kinect] >= 0) {
        EXPECT_NEAR(f.depth_device_s - last[f.kinect], 1 / 30.0, 0.008);
      }
      last[f.kinect] = f.depth_device_s;
    }
  }
  EXPECT_GE(sets, 8);
}

TEST(WriteSequence, ForegroundOnly) {
  SynthOptions o = Short("hand_on_hip", 0.3);
  o.foreground_only = true;
  const fs::path out = Scratch("fg");
  const SynthSummary s = WriteSequence(o, out);
  const SequenceInfo info = ReadSequenceInfo(out / "sequence.yml");
  EXPECT_TRUE(info.foreground_only);
  EXPECT_EQ(info.kinects, 4);  // the views the clouds name (datasets/FORMAT.md)
  EXPECT_FALSE(fs::exists(out / "kinect0"));
  const auto files = ListForegroundClouds(out / "foreground");
  ASSERT_EQ(static_cast<int>(files.size()), s.frame_sets);
  ASSERT_GE(files.size(), 8u);
  const ForegroundCloud cloud = ReadForegroundPcd(files[0].file);
  EXPECT_GT(cloud.xyz.size(), 5000u);
  std::array<int, 4> per_view{};
  for (size_t i = 0; i < cloud.xyz.size(); ++i) {
    ASSERT_LT(cloud.view[i], 4);
    ++per_view[cloud.view[i]];
    // The subject stands near the centre, 1.75 m tall.
    EXPECT_LT(cloud.xyz[i].head<2>().norm(), 1.3f);
    EXPECT_GT(cloud.xyz[i].z(), -0.05f);
    EXPECT_LT(cloud.xyz[i].z(), 1.95f);
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(per_view[k], 1000) << "view " << k;
  EXPECT_TRUE(fs::exists(out / "vicon" / "skeleton.csv"));
  EXPECT_TRUE(fs::exists(out / "truth" / "joints.csv"));
  EXPECT_TRUE(fs::exists(out / "calibration" / "vicon.yml"));
}

TEST(WriteSequence, ForegroundCloudsAreTheRawFramesBackProjected) {
  // Same scenario and seed: each cloud is exactly the labelled valid pixels
  // of the raw sequence's depth frames, decoded and back-projected with the
  // written calibration (noise and holes included).
  SynthOptions o = Short("arms_cross", 0.12);
  const fs::path raw_dir = Scratch("fg_vs_raw_raw"), fg_dir = Scratch("fg_vs_raw_fg");
  WriteSequence(o, raw_dir);
  o.foreground_only = true;
  WriteSequence(o, fg_dir);
  const SequenceInfo info = ReadSequenceInfo(raw_dir / "sequence.yml");
  const auto clouds = ListForegroundClouds(fg_dir / "foreground");
  ASSERT_GE(clouds.size(), 2u);
  const ForegroundCloud cloud = ReadForegroundPcd(clouds[1].file);
  double mean_time = 0;
  size_t total = 0;
  for (int k = 0; k < 4; ++k) {
    const fs::path dir = raw_dir / ("kinect" + std::to_string(k));
    std::ifstream index(dir / "INDEX.txt");
    std::string line;
    std::vector<FrameFileName> depth;
    while (std::getline(index, line)) {
      FrameFileName f;
      if (ParseFrameFileName(line, &f) && f.kind == 'd') depth.push_back(f);
    }
    ASSERT_GE(depth.size(), 2u);
    const FrameFileName& f = depth[1];
    mean_time += f.host_time / 4;
    const KinectCalibration c = ReadKinectCalibration(
        raw_dir / "calibration" / ("kinect" + std::to_string(k) + ".yml"), info);
    const ImageF z =
        DecodeDepth(ReadRawDepthPgm(dir / f.file_name, 640, 480), DepthLut(c.depth));
    const ImageU8 labels =
        ReadPgm8(raw_dir / "truth" / ("kinect" + std::to_string(k)) /
                     FormatFrameFileName('l', f.host_time, f.dev_ts, "pgm"),
                 640, 480);
    const DepthProjector projector(c);
    std::vector<Eigen::Vector3f> expected;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u)
        if (z.at(u, v) > 0 && labels.at(u, v) != 0)
          expected.push_back(projector.WorldPoint(u, v, z.at(u, v)));
    std::vector<Eigen::Vector3f> got;
    for (size_t i = 0; i < cloud.xyz.size(); ++i)
      if (cloud.view[i] == k) got.push_back(cloud.xyz[i]);
    ASSERT_EQ(got.size(), expected.size()) << "view " << k;
    for (size_t i = 0; i < got.size(); i += 97)
      EXPECT_LT((got[i] - expected[i]).norm(), 1e-5f);
    total += got.size();
  }
  EXPECT_EQ(total, cloud.xyz.size());
  EXPECT_NEAR(clouds[1].host_time, mean_time, 1e-6);
}

#ifdef MKPOSE_BINARY
int RunMkpose(const std::string& args) {
  const std::string cmd = std::string(MKPOSE_BINARY) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SynthCommand, InfoAcceptsEveryScenarioInEveryEncoding) {
  // Each scenario in one of the four encoding pairs (all pairs used), and
  // two of them foreground-only; short, so the suite stays quick.
  const char* depth[] = {"raw11_pgm", "raw11_packed"};
  const char* color[] = {"bayer_grbg", "rgb24"};
  int i = 0;
  for (const auto& info : Scenarios()) {
    const fs::path out = Scratch(std::string("cli_") + info.name);
    std::string args = std::string("synth --quiet --scenario ") + info.name + " --out " +
                       out.string() + " --seconds 0.15 --depth-encoding " + depth[i % 2] +
                       " --color-encoding " + color[(i / 2) % 2];
    if (i == 2 || i == 5) args += " --foreground-only";
    ASSERT_EQ(RunMkpose(args), 0) << args;
    EXPECT_EQ(RunMkpose("info " + out.string()), 0) << info.name;
    ++i;
  }
}

TEST(SynthCommand, CommandLine) {
  EXPECT_EQ(RunMkpose("synth --list"), 0);
  EXPECT_EQ(RunMkpose("synth --help"), 0);
  EXPECT_EQ(RunMkpose("synth --scenario tpose"), 2);  // no --out
  EXPECT_EQ(RunMkpose("synth --scenario nope --out " + Scratch("cli_bad").string()), 1);
  EXPECT_EQ(RunMkpose("synth --scenario tpose --out " + Scratch("cli_bad").string() +
                      " --set synth.kinect.jitter_ms=-3"),
            1);
  EXPECT_EQ(RunMkpose("synth --scenario tpose --out " + Scratch("cli_bad").string() +
                      " --bogus"),
            2);
  const fs::path out = Scratch("cli_set");
  ASSERT_EQ(RunMkpose("synth --quiet --scenario tpose --seconds 0.1 --seed 4 --out " +
                      out.string() + " --set synth.rig.calib_error_px=0"),
            0);
  const std::string config = ReadAll(out / "truth" / "synth.yml");
  EXPECT_NE(config.find("synth.rig.calib_error_px: 0"), std::string::npos);
  EXPECT_NE(config.find("synth.seed: 4"), std::string::npos);
}
#endif

}  // namespace
}  // namespace mkpose
