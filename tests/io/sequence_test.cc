#include "mkpose/io/sequence.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "mkpose/util/error.h"
#include "sequence_fixture.h"

namespace mkpose {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::FreshDir;
using ::testing::HasSubstr;
using testing::MakeCalibration;

void WriteText(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

// Runs f, expects an InputError, returns its message.
using testing::InputErrorOf;

TEST(SequenceInfo, RoundTrip) {
  const fs::path dir = FreshDir("seqinfo_roundtrip");
  SequenceInfo info;
  info.name = "handshake";
  info.kinects = 3;
  info.subjects = {"Worker1", "Worker2"};
  info.depth_encoding = DepthEncoding::kRaw11Packed;
  info.color_encoding = ColorEncoding::kRgb24;
  info.depth_width = 320;
  info.depth_height = 240;
  info.color_width = 640;
  info.color_height = 480;
  info.synthetic = true;
  WriteSequenceInfo(dir / "sequence.yml", info);
  const SequenceInfo r = ReadSequenceInfo(dir / "sequence.yml");
  EXPECT_EQ(r.name, "handshake");
  EXPECT_EQ(r.kinects, 3);
  EXPECT_EQ(r.subjects, info.subjects);
  EXPECT_EQ(r.depth_encoding, DepthEncoding::kRaw11Packed);
  EXPECT_EQ(r.color_encoding, ColorEncoding::kRgb24);
  EXPECT_EQ(r.depth_width, 320);
  EXPECT_EQ(r.depth_height, 240);
  EXPECT_EQ(r.color_width, 640);
  EXPECT_EQ(r.color_height, 480);
  EXPECT_TRUE(r.synthetic);
  EXPECT_FALSE(r.foreground_only);
}

TEST(SequenceInfo, ReadsFormatMdExampleWithQuotedAndUnquotedStrings) {
  const fs::path dir = FreshDir("seqinfo_format");
  // FORMAT.md's example verbatim, then the same with quoted strings.
  WriteText(dir / "sequence.yml",
            "%YAML:1.0\n---\nname: tpose\nkinects: 4\nsubjects: [ Worker1 ]\n"
            "depth_encoding: raw11_pgm\ncolor_encoding: bayer_grbg\n"
            "depth_size: [ 640, 480 ]\ncolor_size: [ 640, 480 ]\nsynthetic: 1\n");
  SequenceInfo a = ReadSequenceInfo(dir / "sequence.yml");
  EXPECT_EQ(a.name, "tpose");
  EXPECT_EQ(a.kinects, 4);
  ASSERT_EQ(a.subjects.size(), 1u);
  EXPECT_EQ(a.subjects[0], "Worker1");
  EXPECT_EQ(a.depth_encoding, DepthEncoding::kRaw11Pgm);
  EXPECT_EQ(a.color_encoding, ColorEncoding::kBayerGrbg);
  EXPECT_EQ(a.depth_width, 640);
  EXPECT_EQ(a.color_height, 480);
  EXPECT_TRUE(a.synthetic);
  WriteText(dir / "sequence.yml",
            "%YAML:1.0\n---\nname: \"tpose\"\nkinects: 4\nsubjects: [ \"Worker1\", "
            "'Worker2' ]\n"
            "depth_encoding: \"raw11_packed\"\ncolor_encoding: 'rgb24'\n"
            "depth_size: [ 640, 480 ]\ncolor_size: [ 1280, 1024 ]\nsynthetic: 0\n");
  SequenceInfo b = ReadSequenceInfo(dir / "sequence.yml");
  EXPECT_EQ(b.subjects, (std::vector<std::string>{"Worker1", "Worker2"}));
  EXPECT_EQ(b.depth_encoding, DepthEncoding::kRaw11Packed);
  EXPECT_EQ(b.color_encoding, ColorEncoding::kRgb24);
  EXPECT_EQ(b.color_width, 1280);
  EXPECT_FALSE(b.synthetic);
}

// What a generic YAML writer (PyYAML, yaml-cpp) puts: no %YAML directive, or
// "%YAML 1.2" with a space, indented block lists. (OpenCV cannot read block
// list items at the key's own indentation, which PyYAML writes by default.)
TEST(SequenceInfo, ReadsGenericYamlWriterOutput) {
  const fs::path dir = FreshDir("seqinfo_generic");
  const std::string body =
      "name: tpose\nkinects: 4\nsubjects:\n  - Worker1\n  - Worker2\n"
      "depth_encoding: raw11_pgm\ncolor_encoding: bayer_grbg\n"
      "depth_size:\n  - 640\n  - 480\ncolor_size: [640, 480]\nsynthetic: 1\n";
  for (const std::string& header :
       {std::string(""), std::string("---\n"), std::string("%YAML 1.2\n---\n"),
        std::string("%YAML:1.0\n---\n")}) {
    SCOPED_TRACE(header);
    WriteText(dir / "sequence.yml", header + body);
    const SequenceInfo info = ReadSequenceInfo(dir / "sequence.yml");
    EXPECT_EQ(info.kinects, 4);
    EXPECT_EQ(info.subjects.size(), 2u);
    EXPECT_EQ(info.depth_height, 480);
  }
}

TEST(SequenceInfo, ForegroundOnlyByKeyOrByFolders) {
  const fs::path dir = FreshDir("seqinfo_fg");
  WriteText(
      dir / "sequence.yml",
      "%YAML:1.0\n---\nname: fg\nkind: foreground\nkinects: 4\nsubjects: [ Worker1 ]\n");
  EXPECT_TRUE(ReadSequenceInfo(dir / "sequence.yml").foreground_only);
  // No kind key: a foreground/ folder without kinect0/ makes it one.
  WriteText(dir / "sequence.yml",
            "%YAML:1.0\n---\nname: fg\nkinects: 4\nsubjects: [ Worker1 ]\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(dir / "sequence.yml"); }),
              HasSubstr("depth_encoding"));
  fs::create_directories(dir / "foreground");
  EXPECT_TRUE(ReadSequenceInfo(dir / "sequence.yml").foreground_only);
}

TEST(SequenceInfo, BadInputNamesFileAndKey) {
  const fs::path dir = FreshDir("seqinfo_bad");
  const fs::path yml = dir / "sequence.yml";
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              AllOf(HasSubstr(yml.string()), HasSubstr("not found")));
  WriteText(yml, "%YAML:1.0\n---\nname: x\nsubjects: [ W ]\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              AllOf(HasSubstr(yml.string()), HasSubstr("missing key 'kinects'")));
  WriteText(yml,
            "%YAML:1.0\n---\nkinects: 4\nsubjects: [ W ]\ndepth_encoding: raw12\n"
            "color_encoding: rgb24\ndepth_size: [640, 480]\ncolor_size: [640, 480]\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }), HasSubstr("depth_encoding"));
  WriteText(yml,
            "%YAML:1.0\n---\nkinects: 4\nsubjects: [ W ]\ndepth_encoding: raw11_pgm\n"
            "color_encoding: rgb24\ndepth_size: [640]\ncolor_size: [640, 480]\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }), HasSubstr("depth_size"));
  WriteText(yml, "%YAML:1.0\n---\nkinects: [ 4\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }), HasSubstr(yml.string()));
  WriteText(yml, "");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }), HasSubstr(yml.string()));
  WriteText(yml, "- x\n- y\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }), HasSubstr("top level is a list"));
  WriteText(yml, "s: 1\n...\n1");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              HasSubstr("does not hold exactly one YAML document"));
  WriteText(yml, "kinects: 4\nsubjects: [ W\nname: x: y\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }), HasSubstr("not valid YAML: line"));
  const std::string valid =
      "kinects: 4\ndepth_encoding: raw11_pgm\ncolor_encoding: rgb24\n"
      "depth_size: [640, 480]\ncolor_size: [640, 480]\n";
  WriteText(yml, "kinects: 99999999999\nsubjects: [ W ]\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              HasSubstr("key 'kinects' = 99999999999 is an integer out of range"));
  WriteText(yml, valid + "subjects: [ W, V, W ]\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              HasSubstr("subject 'W' is listed twice"));
  WriteText(yml, valid + "subjects: [ W ]\nsynthetic: 7\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              HasSubstr("key 'synthetic' = 7, expected 0 or 1"));
  // Written twice, a key is an error, not its first value.
  WriteText(yml, valid + "subjects: [ W ]\nkinects: 2\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              HasSubstr("key 'kinects' is written twice"));
  WriteText(yml, valid + "subjects: [ W ]\nm: { rows: 1, cols: 1, rows: 2 }\n");
  EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
              HasSubstr("key 'm.rows' is written twice"));
}

// Each of these made OpenCV 4.6's FileStorage parser loop forever (found by
// fuzz_yaml; the reader was OpenCV's then). Each must be an InputError naming
// the file, and return.
TEST(SequenceInfo, InputsThatHungOpenCvAreRefused) {
  const fs::path dir = FreshDir("seqinfo_hangs");
  const fs::path yml = dir / "sequence.yml";
  for (const std::string& text :
       {std::string(" - x\n- y\n- z\n"), std::string("s: 1\n...\n1"),
        std::string("!Y - 32\n 42 -0\n#"), std::string("\xEF\xBB\xBF...-\n1"),
        std::string(" ...-\n \n ["), std::string("---...-\n1"),
        std::string(" \xFF\xFF\xFF\xFF\xFF\xFF\xFF\xFF\xFF\xFF:1.\n..*-\n\n1"),
        // ...and these made yaml-cpp's LoadAll make empty documents forever.
        std::string(",*1s"), std::string("%YAML:1.0\n,--\nserial: A\n")}) {
    SCOPED_TRACE(text);
    WriteText(yml, text);
    EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }), HasSubstr(yml.string()));
  }
}

// PyYAML's default block style puts list items at the key's own indentation,
// which OpenCV could not read; numbers as YAML's core schema writes them.
TEST(SequenceInfo, ReadsBlockListsAtKeyIndentationAndYamlNumberForms) {
  const fs::path dir = FreshDir("seqinfo_pyyaml");
  const fs::path yml = dir / "sequence.yml";
  WriteText(yml,
            "%YAML 1.1\n---\nname: '007'\nkinects: +4\nsubjects:\n- Worker1\n- 42\n"
            "depth_encoding: raw11_pgm\ncolor_encoding: bayer_grbg\n"
            "depth_size:\n- 640\n- 480\ncolor_size: [640, 480]\nsynthetic: 1.0\n");
  const SequenceInfo info = ReadSequenceInfo(yml);
  EXPECT_EQ(info.name, "007");
  EXPECT_EQ(info.kinects, 4);
  EXPECT_EQ(info.subjects, (std::vector<std::string>{"Worker1", "42"}));
  EXPECT_EQ(info.depth_width, 640);
  EXPECT_TRUE(info.synthetic);
  // A quoted number is a string, as in any YAML reader; 4.5 is no integer.
  for (const char* kinects : {"'4'", "4.5", "4x", "99999999999999999999"}) {
    SCOPED_TRACE(kinects);
    WriteText(yml, std::string("kinects: ") + kinects + "\nsubjects: [ W ]\n");
    EXPECT_THAT(InputErrorOf([&] { ReadSequenceInfo(yml); }),
                HasSubstr("'kinects' is not an integer"));
  }
}

void ExpectCalibrationNear(const KinectCalibration& a, const KinectCalibration& b) {
  EXPECT_EQ(a.serial, b.serial);
  EXPECT_TRUE(a.rgb.K.isApprox(b.rgb.K, 1e-12));
  EXPECT_TRUE(a.ir.K.isApprox(b.ir.K, 1e-12));
  EXPECT_TRUE(a.rgb.dist.isApprox(b.rgb.dist, 1e-12));
  EXPECT_TRUE(a.ir.dist.isApprox(b.ir.dist, 1e-12));
  EXPECT_TRUE(a.rgb_from_ir.matrix().isApprox(b.rgb_from_ir.matrix(), 1e-12));
  EXPECT_TRUE(a.rgb_from_world.matrix().isApprox(b.rgb_from_world.matrix(), 1e-12));
  EXPECT_EQ(a.depth.const_shift, b.depth.const_shift);
  EXPECT_DOUBLE_EQ(a.depth.ref_pix_size_mm, b.depth.ref_pix_size_mm);
  EXPECT_DOUBLE_EQ(a.depth.ref_dist_cm, b.depth.ref_dist_cm);
  EXPECT_DOUBLE_EQ(a.depth.dcmos_emitter_cm, b.depth.dcmos_emitter_cm);
  EXPECT_DOUBLE_EQ(a.rms_rgb_intrinsics, b.rms_rgb_intrinsics);
  EXPECT_DOUBLE_EQ(a.rms_ir_intrinsics, b.rms_ir_intrinsics);
  EXPECT_DOUBLE_EQ(a.rms_rgb_ir_extrinsics, b.rms_rgb_ir_extrinsics);
  EXPECT_DOUBLE_EQ(a.rms_world, b.rms_world);
}

TEST(KinectCalibration, RoundTripTakesSizesFromSequenceInfo) {
  const fs::path dir = FreshDir("kcal_roundtrip");
  KinectCalibration c = MakeCalibration(2, 640, 480);
  c.depth.const_shift = 203;
  c.depth.ref_pix_size_mm = 0.10419999808073;
  WriteKinectCalibration(dir / "kinect2.yml", c);
  SequenceInfo info;
  info.depth_width = 320;
  info.depth_height = 240;
  info.color_width = 1280;
  info.color_height = 1024;
  const KinectCalibration r = ReadKinectCalibration(dir / "kinect2.yml", info);
  ExpectCalibrationNear(r, c);
  EXPECT_EQ(r.ir.width, 320);
  EXPECT_EQ(r.ir.height, 240);
  EXPECT_EQ(r.rgb.width, 1280);
  EXPECT_EQ(r.rgb.height, 1024);
}

// Replaces the first line that starts with `key:` (and the matrix block under
// it) in a written calibration by `replacement`.
std::string ReplaceKey(const std::string& text, const std::string& key,
                       const std::string& replacement) {
  std::istringstream in(text);
  std::string line, out;
  bool skipping = false;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      out += replacement;
      skipping = true;
      continue;
    }
    if (skipping && (line.rfind("   ", 0) == 0)) continue;  // matrix body lines
    skipping = false;
    out += line + "\n";
  }
  return out;
}

TEST(KinectCalibration, MissingKeyOrWrongShapeNamesFileAndKey) {
  const fs::path dir = FreshDir("kcal_bad");
  const fs::path good = dir / "good.yml", bad = dir / "kinect0.yml";
  WriteKinectCalibration(good, MakeCalibration(0, 640, 480));
  std::ifstream in(good);
  const std::string text((std::istreambuf_iterator<char>(in)),
                         std::istreambuf_iterator<char>());
  SequenceInfo info;
  const struct {
    std::string key, replacement, expect;
  } cases[] = {
      {"depth_ref_dist", "", "missing key 'depth_ref_dist'"},
      {"rgb_from_world_t", "", "missing key 'rgb_from_world_t'"},
      {"serial", "", "missing key 'serial'"},
      {"ir_K",
       "ir_K: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n   data: [ 1., 0., 3., "
       "0., "
       "1., 2. ]\n",
       "'ir_K' is 2x3, expected 3x3"},
      {"rgb_dist",
       "rgb_dist: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n   data: [ 0., 0., "
       "0., 0. ]\n",
       "'rgb_dist' is 1x4, expected 1x5"},
      {"rgb_from_ir_R",
       "rgb_from_ir_R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 2., "
       "0., 0., "
       "0., 1., 0., 0., 0., 1. ]\n",
       "'rgb_from_ir_R' is not a rotation"},
      {"rgb_K",
       "rgb_K: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0. ]\n",
       "rgb_K"},
      {"depth_const_shift", "depth_const_shift: abc\n",
       "'depth_const_shift' is not an integer"},
      {"rgb_K",
       "rgb_K: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: 3d\n   data: [ 1., 0., 3., "
       "0., 1., 2., 0., 0., 1. ]\n",
       "'rgb_K' has 3 channels, expected 1"},
      {"rgb_K",
       "rgb_K: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 3., "
       "0., '1.', 2., 0., 0., 1. ]\n",
       "'rgb_K' has a non-numeric element"},
      {"rgb_K",
       "rgb_K: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 3., "
       "0., .Nan, 2., 0., 0., 1. ]\n",
       "'rgb_K' has a non-finite element"},
      {"depth_ref_dist", "depth_ref_dist: -.inf\n", "'depth_ref_dist' is not finite"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key);
    WriteText(bad, ReplaceKey(text, c.key, c.replacement));
    EXPECT_THAT(InputErrorOf([&] { ReadKinectCalibration(bad, info); }),
                AllOf(HasSubstr(bad.string()), HasSubstr(c.expect)));
  }
}

TEST(ViconCalibration, RoundTripKeepsHostTimePrecision) {
  const fs::path dir = FreshDir("vcal_roundtrip");
  ViconCalibration c;
  c.world_from_vicon.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  c.world_from_vicon.translation() = Eigen::Vector3d(0.1, -0.2, 0.03);
  c.rate_hz = 120;
  c.first_frame_host_time = 1400000123.456789;
  WriteViconCalibration(dir / "vicon.yml", c);
  const ViconCalibration r = ReadViconCalibration(dir / "vicon.yml");
  EXPECT_TRUE(r.world_from_vicon.matrix().isApprox(c.world_from_vicon.matrix(), 1e-12));
  EXPECT_EQ(r.rate_hz, 120);
  EXPECT_NEAR(r.first_frame_host_time, c.first_frame_host_time, 1e-6);
  // What a generic writer may put: plain lists for the matrices, numbers as
  // 1.2e+2, .5 and 0.
  WriteText(dir / "vicon.yml",
            "world_from_vicon_R: [0., -1, 0, 1, 0., 0, 0, 0, 1.]\n"
            "world_from_vicon_t: [.5, -2.5e-1, 1.0E+00]\nrate_hz: 1.2e+2\n"
            "first_frame_host_time: 0.\n");
  const ViconCalibration g = ReadViconCalibration(dir / "vicon.yml");
  EXPECT_EQ(g.world_from_vicon.linear()(0, 1), -1.0);
  EXPECT_EQ(g.world_from_vicon.linear()(1, 0), 1.0);
  EXPECT_EQ(g.world_from_vicon.translation(), Eigen::Vector3d(0.5, -0.25, 1.0));
  EXPECT_EQ(g.rate_hz, 120);
  EXPECT_EQ(g.first_frame_host_time, 0);
  WriteText(dir / "vicon.yml", "%YAML:1.0\n---\nrate_hz: 100\n");
  EXPECT_THAT(InputErrorOf([&] { ReadViconCalibration(dir / "vicon.yml"); }),
              HasSubstr("missing key 'world_from_vicon_R'"));
}

}  // namespace
}  // namespace mkpose
