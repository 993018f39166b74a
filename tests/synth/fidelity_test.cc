// Fidelity of the generated sequences, read back with the io module: depth
// decodes onto the rendered surface within the sensor noise in every view,
// the views agree, labels match depth pixel for pixel, the sensor artefacts
// are where a Kinect has them, and the Vicon markers sit on the skin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "scratch.h"
#include "mkpose/io/kinect.h"
#include "mkpose/io/pnm.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/vicon.h"
#include "mkpose/synth/synth.h"
#include "mkpose/util/log.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * v.size()));
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i];
}

SynthOptions Options(const std::string& scenario, double seconds) {
  SetQuiet(true);
  SynthOptions o;
  o.scenario = scenario;
  o.seconds = seconds;
  o.seed = 3;
  return o;
}

// The body surfaces alone (no scene) at a host time.
SurfaceMesh Bodies(const SequenceGenerator& gen, double host_time) {
  SurfaceMesh m;
  gen.scenario().AppendMesh(gen.ScenarioTime(host_time), &m);
  return m;
}

std::vector<std::string> IndexNames(const fs::path& dir, char kind) {
  std::vector<std::string> out;
  std::ifstream f(dir / "INDEX.txt");
  std::string line;
  while (std::getline(f, line))
    if (!line.empty() && line[0] == kind) out.push_back(line);
  return out;
}

class FidelityFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = mkpose::testing::SynthScratch() / "fidelity_tpose";
    WriteSequence(Options("tpose", 0.3), dir_);
    SynthOptions o = Options("tpose", 0.3);
    o.depth_encoding = "raw11_packed";
    o.color_encoding = "rgb24";
    dir2_ = mkpose::testing::SynthScratch() / "fidelity_tpose_packed";
    WriteSequence(o, dir2_);
  }
  static fs::path dir_, dir2_;
};
fs::path FidelityFiles::dir_, FidelityFiles::dir2_;

struct ViewStats {
  std::vector<double> body_distance_m;  // valid labelled pixels to the body surface
  std::vector<double> floor_z_m;        // valid label-0 pixels that see the floor
  int label_pixels = 0, valid_label_pixels = 0, wrong_segment = 0;
  int scene_pixels_on_body = 0, scene_pixels = 0;
};

// Back-projects every other pixel of one decoded depth frame with the given
// calibration and compares it with the true surfaces.
ViewStats Compare(const ImageU16& raw, const ImageU8& labels,
                  const KinectCalibration& calibration, const SurfaceMesh& bodies,
                  const SurfaceMesh& scene) {
  ViewStats s;
  const DepthLut lut(calibration.depth);
  const DepthProjector projector(calibration);
  const ImageF depth = DecodeDepth(raw, lut);
  const MeshDistanceField body_field(bodies, 0.03);
  const MeshDistanceField scene_field(scene, 0.1);
  for (int v = 0; v < depth.height; v += 2)
    for (int u = 0; u < depth.width; u += 2) {
      const int label = labels.at(u, v);
      const float z = depth.at(u, v);
      if (label != 0) ++s.label_pixels;
      if (!(z > 0)) continue;
      const Eigen::Vector3d p = projector.WorldPoint(u, v, z).cast<double>();
      if (label != 0) {
        ++s.valid_label_pixels;
        int nearest = 0;
        s.body_distance_m.push_back(body_field.Distance(p, 0.2, &nearest));
        if (nearest != label) ++s.wrong_segment;
      } else {
        ++s.scene_pixels;
        // A scene pixel never sees the body (beyond the noise).
        if (body_field.Distance(p, 0.02) < 0.02 && scene_field.Distance(p, 0.3) > 0.05)
          ++s.scene_pixels_on_body;
        if (std::abs(p.z()) < 0.1 && p.head<2>().norm() < 2.0)
          s.floor_z_m.push_back(p.z());
      }
    }
  return s;
}

TEST_F(FidelityFiles, DepthLandsOnTheRenderedSurfaceInEveryView) {
  const SequenceInfo info = ReadSequenceInfo(dir_ / "sequence.yml");
  SequenceGenerator gen(Options("tpose", 0.3));
  std::vector<double> floor_medians;
  for (int k = 0; k < info.kinects; ++k) {
    const fs::path kdir = dir_ / ("kinect" + std::to_string(k));
    const auto names = IndexNames(kdir, 'd');
    ASSERT_GE(names.size(), 8u);
    FrameFileName f;
    ASSERT_TRUE(ParseFrameFileName(names[4], &f));
    const ImageU16 raw = ReadRawDepthPgm(kdir / f.file_name, 640, 480);
    const ImageU8 labels =
        ReadPgm8(dir_ / "truth" / ("kinect" + std::to_string(k)) /
                     FormatFrameFileName('l', f.host_time, f.dev_ts, "pgm"),
                 640, 480);
    const SurfaceMesh bodies = Bodies(gen, f.host_time);
    // With the true calibration only the sensor noise remains: the Kinect's
    // disparity step is ~2-3 cm at 3 m, 0.5 raw units of noise ~1.5 cm.
    const ViewStats t =
        Compare(raw, labels, gen.true_calibration(k), bodies, gen.scene_mesh());
    SCOPED_TRACE("kinect " + std::to_string(k));
    ASSERT_GT(t.valid_label_pixels, 1000);
    EXPECT_LT(Percentile(t.body_distance_m, 0.5), 0.012);
    EXPECT_LT(Percentile(t.body_distance_m, 0.9), 0.035);
    // Most valid labelled pixels are nearest to their own segment (the rest
    // lie at joints, where segments meet).
    EXPECT_LT(t.wrong_segment, 0.15 * t.valid_label_pixels);
    // Shadows, edges and the right columns take some, not most, of the subject.
    EXPECT_GT(t.valid_label_pixels, 0.7 * t.label_pixels);
    EXPECT_LT(t.scene_pixels_on_body, 0.002 * t.scene_pixels);
    // With the written calibration (about 1 px of error) a little more.
    const KinectCalibration written = ReadKinectCalibration(
        dir_ / "calibration" / ("kinect" + std::to_string(k) + ".yml"), info);
    const ViewStats w = Compare(raw, labels, written, bodies, gen.scene_mesh());
    EXPECT_LT(Percentile(w.body_distance_m, 0.5), 0.02);
    EXPECT_LT(Percentile(w.body_distance_m, 0.9), 0.05);
    ASSERT_GT(w.floor_z_m.size(), 1000u);
    floor_medians.push_back(Percentile(w.floor_z_m, 0.5));
    EXPECT_NEAR(floor_medians.back(), 0.0, 0.015);
  }
  // The four views agree on where the floor is.
  const auto [lo, hi] = std::minmax_element(floor_medians.begin(), floor_medians.end());
  EXPECT_LT(*hi - *lo, 0.02);
}

TEST_F(FidelityFiles, LabelsMatchDepthPixelForPixel) {
  // Same seed, other encodings: identical raw values and colour.
  for (int k = 0; k < 4; ++k) {
    const fs::path a = dir_ / ("kinect" + std::to_string(k));
    const fs::path b = dir2_ / ("kinect" + std::to_string(k));
    const auto da = IndexNames(a, 'd'), db = IndexNames(b, 'd');
    ASSERT_EQ(da.size(), db.size());
    for (size_t i = 0; i < da.size(); i += 3) {
      FrameFileName fa, fb;
      ASSERT_TRUE(ParseFrameFileName(da[i], &fa));
      ASSERT_TRUE(ParseFrameFileName(db[i], &fb));
      EXPECT_EQ(fa.host_time, fb.host_time);
      const ImageU16 ra = ReadRawDepthPgm(a / da[i], 640, 480);
      const ImageU16 rb = ReadRawDepthPacked(b / db[i], 640, 480);
      EXPECT_TRUE(ra.data == rb.data);
      const ImageU8 la =
          ReadPgm8(dir_ / "truth" / ("kinect" + std::to_string(k)) /
                       FormatFrameFileName('l', fa.host_time, fa.dev_ts, "pgm"),
                   640, 480);
      int labelled = 0;
      for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u) {
          // Rightmost 8 columns: never a depth.
          if (u >= 632) {
            EXPECT_EQ(ra.at(u, v), kRawDepthInvalid);
          }
          if (la.at(u, v) != 0) {
            ++labelled;
            EXPECT_EQ(la.at(u, v), LabelOf(0, SegmentOfLabel(la.at(u, v))));
          }
        }
      EXPECT_GT(labelled, 3000);
    }
    const auto ca = IndexNames(a, 'b'), cb = IndexNames(b, 'r');
    ASSERT_EQ(ca.size(), cb.size());
    const ImageU8 bayer = ReadPgm8(a / ca[0], 640, 480);
    const ImageU8 rgb = ReadPpm(b / cb[0], 640, 480);
    EXPECT_TRUE(MosaicGrbg(rgb).data == bayer.data);
  }
}

TEST(Fidelity, ShadowsFallLeftOfForegroundEdges) {
  // The projector is 7.5 cm to the IR camera's right (+x): the background
  // just left of a foreground edge is not lit.
  SynthOptions o = Options("tpose", 0.2);
  o.kinect.edge_dropout = 0;
  SequenceGenerator gen(o);
  ImageU16 raw;
  ImageU8 labels;
  ImageF z;
  int left = 0, right = 0;
  for (int k = 0; k < 4; ++k) {
    gen.RenderDepth(k, o.start_host_time + 0.1, 0, &raw, &labels, &z);
    for (int v = 0; v < 480; ++v)
      for (int u = 1; u + 1 < 600; ++u) {
        if (labels.at(u, v) != 0 || raw.at(u, v) != kRawDepthInvalid || !(z.at(u, v) > 0))
          continue;
        if (labels.at(u + 1, v) != 0) ++left;
        if (labels.at(u - 1, v) != 0) ++right;
      }
  }
  // A few shadows fall right of a subject edge too: on the subject's own
  // surfaces between legs and arms.
  EXPECT_GT(left, 500);
  EXPECT_LT(right, 0.15 * left);
  // No shadow model: no holes beside the subject at all.
  o.kinect.shadows = false;
  SequenceGenerator flat(o);
  int holes = 0;
  flat.RenderDepth(0, o.start_host_time + 0.1, 0, &raw, &labels, &z);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 632; ++u)
      if (z.at(u, v) > 0 && z.at(u, v) < 7.5 && raw.at(u, v) == kRawDepthInvalid) ++holes;
  EXPECT_EQ(holes, 0);
}

TEST(Fidelity, DisparityIsQuantisedAndNoisy) {
  // A noiseless render decodes to the nearest raw step of the true depth; with
  // noise the raw values scatter by about the configured sigma.
  SynthOptions o = Options("tpose", 0.2);
  o.kinect.depth_noise_raw = 0;
  o.kinect.edge_dropout = 0;
  SequenceGenerator gen(o);
  ImageU16 raw;
  ImageU8 labels;
  ImageF z;
  gen.RenderDepth(1, o.start_host_time + 0.1, 0, &raw, &labels, &z);
  const DepthModel& m = gen.true_calibration(1).depth;
  double sum2 = 0;
  int n = 0, exact = 0;
  for (int v = 0; v < 480; v += 3)
    for (int u = 0; u < 632; u += 3) {
      if (raw.at(u, v) == kRawDepthInvalid) continue;
      const double r = RawFromDepthContinuous(m, z.at(u, v));
      EXPECT_LE(std::abs(raw.at(u, v) - r), 0.5 + 1e-6);
      exact += std::abs(raw.at(u, v) - RawFromDepthM(m, z.at(u, v))) <= 1;
      ++n;
    }
  EXPECT_EQ(exact, n);
  SynthOptions noisy = o;
  noisy.kinect.depth_noise_raw = 2.0;
  SequenceGenerator gen2(noisy);
  ImageU16 raw2;
  gen2.RenderDepth(1, o.start_host_time + 0.1, 0, &raw2, &labels, &z);
  n = 0;
  for (int v = 0; v < 480; v += 3)
    for (int u = 0; u < 632; u += 3) {
      if (raw2.at(u, v) == kRawDepthInvalid || raw.at(u, v) == kRawDepthInvalid) continue;
      const double d = raw2.at(u, v) - RawFromDepthContinuous(m, z.at(u, v));
      sum2 += d * d;
      ++n;
    }
  ASSERT_GT(n, 1000);
  // sigma^2 + 1/12 for the rounding.
  EXPECT_NEAR(std::sqrt(sum2 / n), std::sqrt(4.0 + 1.0 / 12), 0.15);
}

TEST(Fidelity, ColourHasSensorNoise) {
  // The static wall seen at two instants differs by the sensor noise only.
  for (double sigma : {0.0, 1.5, 4.0}) {
    SynthOptions o = Options("tpose", 0.2);
    o.kinect.color_noise = sigma;
    SequenceGenerator gen(o);
    ImageU8 a, b;
    gen.RenderColor(0, o.start_host_time + 0.01, &a);
    gen.RenderColor(0, o.start_host_time + 0.05, &b);
    double sum2 = 0;
    int n = 0;
    for (int v = 0; v < 40; ++v)  // top rows: walls, never the subject
      for (int u = 0; u < 640; ++u)
        for (int c = 0; c < 3; ++c) {
          const int x = a.at(u, v, c), y = b.at(u, v, c);
          if (x < 20 || x > 235) continue;
          sum2 += (x - y) * (x - y);
          ++n;
        }
    ASSERT_GT(n, 10000);
    // Rounded noise: variance sigma^2 + 1/12 per frame (0 without noise).
    const double expected = sigma > 0 ? std::sqrt(2 * (sigma * sigma + 1.0 / 12)) : 0.0;
    EXPECT_NEAR(std::sqrt(sum2 / n), expected, 0.1 + 0.05 * sigma) << sigma;
  }
}

TEST(Fidelity, ContinuousInverseMatchesIoModel) {
  const DepthModel m;
  for (double z = 0.5; z < 7.5; z += 0.0137) {
    const double r = RawFromDepthContinuous(m, z);
    EXPECT_NEAR(DepthMmFromRaw(m, static_cast<int>(std::floor(r))) / 1000, z, 0.2);
    EXPECT_LE(std::abs(std::lround(r) - RawFromDepthM(m, z)), 1);
    // Exact at the continuous value: invert the formula back.
    const double fixed = (r - 4.0 * m.const_shift) / 4.0 - 0.375;
    const double metric = fixed * m.ref_pix_size_mm;
    const double mm =
        10.0 * (metric * m.ref_dist_cm / (m.dcmos_emitter_cm - metric) + m.ref_dist_cm);
    EXPECT_NEAR(mm / 1000, z, 1e-9);
  }
}

TEST(Fidelity, SelfContactStillLandsOnTheSurface) {
  // hand_on_hip after the blend: the hand touches the pelvis; every view's
  // labelled depth still lands on the body within the noise.
  SynthOptions o = Options("hand_on_hip", 3.0);
  SequenceGenerator gen(o);
  const double t = o.start_host_time + 2.5;
  const SurfaceMesh bodies = Bodies(gen, t);
  ImageU16 raw;
  ImageU8 labels;
  for (int k = 0; k < 4; ++k) {
    gen.RenderDepth(k, t, 0, &raw, &labels);
    const ViewStats s =
        Compare(raw, labels, gen.written_calibration(k), bodies, gen.scene_mesh());
    SCOPED_TRACE("kinect " + std::to_string(k));
    EXPECT_LT(Percentile(s.body_distance_m, 0.5), 0.02);
    EXPECT_LT(Percentile(s.body_distance_m, 0.9), 0.05);
  }
}

TEST(Fidelity, ForegroundPointLabelsAreTheSurfaceTheyLieOn) {
  // RenderForeground's per-point truth labels (for tests of other modules):
  // each point lies near its own labelled segment, noise included.
  SynthOptions o = Options("two_workers", 0.2);
  SequenceGenerator gen(o);
  ForegroundCloud cloud;
  std::vector<uint8_t> labels;
  const double t = gen.RenderForeground(2, &cloud, &labels);
  ASSERT_EQ(labels.size(), cloud.xyz.size());
  ASSERT_GT(cloud.xyz.size(), 10000u);
  const SurfaceMesh bodies = Bodies(gen, t);
  const MeshDistanceField field(bodies, 0.03);
  int own = 0, n = 0, subjects[2] = {0, 0};
  for (size_t i = 0; i < cloud.xyz.size(); i += 7) {
    int nearest = 0;
    field.Distance(cloud.xyz[i].cast<double>(), 0.2, &nearest);
    own += nearest == labels[i];
    ++subjects[SubjectOfLabel(labels[i]) == 1 ? 1 : 0];
    ++n;
  }
  EXPECT_GT(own, 0.85 * n);
  EXPECT_GT(subjects[0], 0.3 * n);
  EXPECT_GT(subjects[1], 0.3 * n);
}

// Vicon markers: on the skin (within 2 cm of the surface), outside the bone
// (farther than 2 cm from the true joint centre), in every frame.
void CheckVicon(const std::string& scenario, double seconds) {
  SynthOptions o = Options(scenario, seconds);
  const fs::path dir = mkpose::testing::SynthScratch() / ("vicon_" + scenario);
  o.foreground_only =
      true;  // the Vicon files are the same; this kind is quicker to write
  WriteSequence(o, dir);
  const SequenceInfo info = ReadSequenceInfo(dir / "sequence.yml");
  const ViconCalibration vc = ReadViconCalibration(dir / "calibration" / "vicon.yml");
  EXPECT_EQ(vc.rate_hz, 100);
  SkeletonReader markers(dir / "vicon" / "skeleton.csv", info.subjects, vc);
  SkeletonReader joints(dir / "truth" / "joints.csv", info.subjects, vc);
  SequenceGenerator gen(o);
  std::vector<double> surface, bone;
  for (double t = 0.0; t < seconds; t += 0.07) {
    const double host = o.start_host_time + t;
    const SkeletonSample m = markers.Sample(host);
    const SkeletonSample j = joints.Sample(host);
    const SurfaceMesh bodies = Bodies(gen, host);
    const MeshDistanceField field(bodies, 0.05);
    ASSERT_EQ(m.position.size(), info.subjects.size());
    for (size_t s = 0; s < m.position.size(); ++s) {
      const auto truth = gen.scenario().Joints(static_cast<int>(s), t);
      for (int i = 0; i < kNumJoints; ++i) {
        ASSERT_TRUE(m.visible[s][i] && j.visible[s][i]);
        // truth/joints.csv holds the true centres (interpolated at 100 Hz).
        EXPECT_LT((j.position[s][i] - truth[i]).norm(), 0.01) << JointName(i);
        surface.push_back(field.Distance(m.position[s][i], 0.2));
        bone.push_back((m.position[s][i] - j.position[s][i]).norm());
        EXPECT_LT(surface.back(), 0.025) << scenario << " t " << t << " " << JointName(i);
        EXPECT_GT(bone.back(), 0.015) << scenario << " t " << t << " " << JointName(i);
        EXPECT_LT(bone.back(), 0.16) << JointName(i);
      }
    }
  }
  EXPECT_LT(Percentile(surface, 0.5), 0.008);
  // About half a segment width (sec. 3's Vicon bias).
  EXPECT_GT(Percentile(bone, 0.5), 0.03);
  EXPECT_LT(Percentile(bone, 0.5), 0.10);
}

TEST(Fidelity, ViconMarkersLieOnTheBodySurface) {
  CheckVicon("tpose", 0.4);
  CheckVicon("two_workers", 0.3);
}

TEST(Fidelity, ViconMarkersStayOnTheSurfaceWhileMoving) {
  // Scenario time only (no files): the markers through each whole motion.
  for (const auto& info : Scenarios()) {
    Scenario sc(info.name, {}, 3);
    for (double t = 0.0; t < 4.5; t += 0.25) {
      SurfaceMesh m;
      sc.AppendMesh(t, &m);
      const MeshDistanceField field(m, 0.05);
      for (int s = 0; s < sc.num_subjects(); ++s) {
        const auto markers = sc.Markers(s, t);
        const auto joints = sc.Joints(s, t);
        for (int j = 0; j < kNumJoints; ++j) {
          EXPECT_LT(field.Distance(markers[j], 0.2), 0.03)
              << info.name << " t " << t << " " << JointName(j);
          EXPECT_GT((markers[j] - joints[j]).norm(), 0.015)
              << info.name << " " << JointName(j);
        }
      }
    }
  }
}

}  // namespace
}  // namespace mkpose
