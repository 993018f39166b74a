#include "mkpose/cloud/background.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mkpose/cloud/foreground.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"
#include "scene_testlib.h"

namespace mkpose {
namespace {

using testing::MakeScenario;
using testing::MakeTestRig;
using testing::RenderView;

struct Score {
  int64_t tp = 0, fp = 0, fn = 0;
  double precision() const { return tp + fp ? double(tp) / (tp + fp) : 1.0; }
  double recall() const { return tp + fn ? double(tp) / (tp + fn) : 1.0; }
};

// Counts valid-depth pixels only (FORMAT.md: score foreground on valid depth).
void AddScore(const ImageF& depth, const ImageU8& labels, const ImageU8& mask, Score* s) {
  for (size_t i = 0; i < depth.data.size(); ++i) {
    if (!(depth.data[i] > 0)) continue;
    const bool truth = labels.data[i] != 0, fg = mask.data[i] != 0;
    s->tp += truth && fg;
    s->fp += !truth && fg;
    s->fn += truth && !fg;
  }
}

TEST(BackgroundOptions, ChecksAndRegisters) {
  BackgroundOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.stable_frames = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("stable_frames"), std::string::npos);
  o = BackgroundOptions();
  o.cell.max_z = -1;
  EXPECT_FALSE(o.Check(&why));
  const auto rig = MakeTestRig(64, 48);
  EXPECT_THROW(MinimumBackground(o, rig[0]), OptionError);
  OptionRegistry r;
  BackgroundOptions p;
  p.Register(&r, "cloud.background");
  r.Set("cloud.background.init_frames", "7");
  r.Set("cloud.background.cell.max_z", "1.9");
  EXPECT_EQ(p.init_frames, 7);
  EXPECT_DOUBLE_EQ(p.cell.max_z, 1.9);
}

TEST(MinimumBackground, WrongSizeIsInputError) {
  const auto rig = MakeTestRig(64, 48);
  MinimumBackground bg(BackgroundOptions(), rig[0]);
  ImageU8 mask;
  EXPECT_THROW(bg.Update(ImageF(32, 48)), InputError);
  EXPECT_THROW(bg.Apply(ImageF(64, 48, 2), &mask), InputError);
  EXPECT_NO_THROW(bg.Apply(ImageF(64, 48), &mask));
  EXPECT_EQ(mask.width, 64);
}

TEST(MinimumBackground, InvalidPixelsNeverForeground) {
  const auto rig = MakeTestRig(64, 48);
  MinimumBackground bg(BackgroundOptions(), rig[0]);
  ImageU8 mask;
  for (int f = 0; f < 40; ++f) bg.Apply(ImageF(64, 48, 1, 0.f), &mask);
  for (uint8_t m : mask.data) EXPECT_EQ(m, 0);
  EXPECT_TRUE(bg.initialised());
}

// A static scene (floor, table, cabinet) is all background once initialised.
TEST(MinimumBackground, StaticSceneHasNoForeground) {
  const auto rig = MakeTestRig(160, 120);
  testing::TestScene scene;
  testing::AddFurniture(&scene);
  std::mt19937 rng(1);
  BackgroundOptions o;
  for (const auto& kinect : rig) {
    MinimumBackground bg(o, kinect);
    ImageF depth;
    ImageU8 labels, mask;
    int64_t fg = 0, valid = 0;
    for (int f = 0; f < 60; ++f) {
      RenderView(scene, kinect, {}, &rng, &depth, &labels);
      bg.Apply(depth, &mask);
      if (!bg.initialised()) continue;
      for (size_t i = 0; i < mask.data.size(); ++i) {
        fg += mask.data[i] != 0;
        valid += depth.data[i] > 0;
      }
    }
    EXPECT_LT(fg, valid * 1e-4) << "foreground pixels in a static scene";
  }
}

// Foreground() changes nothing and gives the mask that Apply() then gives on
// the same image; Update() alone moves the model as Apply() does.
TEST(MinimumBackground, ForegroundIsApplyWithoutSideEffects) {
  const auto rig = MakeTestRig(160, 120);
  std::mt19937 rng(2);
  MinimumBackground a(BackgroundOptions(), rig[1]), b(BackgroundOptions(), rig[1]);
  ImageF depth;
  ImageU8 labels, preview, again, ma;
  for (int f = 0; f < 40; ++f) {
    RenderView(MakeScenario("walk", f), rig[1], {}, &rng, &depth, &labels);
    a.Foreground(depth, &preview);
    a.Foreground(depth, &again);
    ASSERT_EQ(preview.data, again.data) << "frame " << f;
    a.Apply(depth, &ma);
    ASSERT_EQ(preview.data, ma.data) << "frame " << f;
    b.Update(depth);
  }
  EXPECT_EQ(a.BackgroundDepth().data, b.BackgroundDepth().data);
  EXPECT_EQ(a.frames(), b.frames());
}

// The acceptance figures per view, on a subject present from the first frame
// (T-pose with a 1.5 cm sway) and on one walking.
void ExpectPrecisionRecall(const std::string& scenario, int frames) {
  const auto rig = MakeTestRig(320, 240);
  std::mt19937 rng(3);
  MultiViewForeground stage(ForegroundOptions(), rig);
  std::vector<Score> scores(rig.size());
  std::vector<ImageF> depth(rig.size());
  std::vector<ImageU8> labels(rig.size());
  Cloud cloud;
  for (int f = 0; f < frames; ++f) {
    const testing::TestScene scene = MakeScenario(scenario, f);
    std::vector<const ImageF*> views;
    for (size_t k = 0; k < rig.size(); ++k) {
      RenderView(scene, rig[k], {}, &rng, &depth[k], &labels[k]);
      views.push_back(&depth[k]);
    }
    const bool init = stage.initialised();
    stage.Process(views, &cloud);
    if (!init) continue;
    for (size_t k = 0; k < rig.size(); ++k)
      AddScore(depth[k], labels[k], stage.masks()[k], &scores[k]);
  }
  for (size_t k = 0; k < rig.size(); ++k) {
    EXPECT_GE(scores[k].precision(), 0.98) << scenario << " view " << k;
    EXPECT_GE(scores[k].recall(), 0.95) << scenario << " view " << k;
    EXPECT_GT(scores[k].tp, 1000) << scenario << " view " << k;
    std::printf("%s view %zu: precision %.4f recall %.4f (%lld pixels)\n",
                scenario.c_str(), k, scores[k].precision(), scores[k].recall(),
                static_cast<long long>(scores[k].tp + scores[k].fn));
  }
}

// A hand that sweeps low over the table top, 2 cm above it, long after the
// subject was found: the table top is background by then (seen out of the
// foreground for scene_frames) and is not grown into, although the hand is
// within the growth's depth step of it and passes in front of it.
int64_t TableFalsePositives(int scene_frames, int64_t* hand_pixels) {
  const auto rig = MakeTestRig(320, 240);
  std::mt19937 rng(4);
  BackgroundOptions o;
  o.scene_frames = scene_frames;
  MinimumBackground bg(o, rig[0]);
  ImageF depth;
  ImageU8 labels, mask;
  int64_t fp = 0;
  *hand_pixels = 0;
  for (int f = 0; f < 130; ++f) {
    testing::TestScene scene = MakeScenario("tpose", f);
    if (f >= 50) {
      const double x = 1.35 + 0.25 * std::sin(2 * M_PI * (f - 50) / 40.0);
      const double z = 0.75 + 0.02 + 0.04;  // table top + 2 cm + radius
      scene.capsules.push_back({{x, -0.15, z}, {x, 0.05, z}, 0.04, 14});
    }
    RenderView(scene, rig[0], {}, &rng, &depth, &labels);
    bg.Apply(depth, &mask);
    if (f < 50) continue;
    for (size_t i = 0; i < mask.data.size(); ++i) {
      if (!mask.data[i] || !(depth.data[i] > 0)) continue;
      if (labels.data[i] != 0) {
        ++*hand_pixels;
        continue;
      }
      const Eigen::Vector3f p =
          bg.projector().WorldPoint(static_cast<int>(i), depth.data[i]);
      fp += p.x() > 1.05 && p.x() < 1.95 && std::abs(p.y()) < 0.45 && p.z() > 0.6;
    }
  }
  return fp;
}

TEST(MinimumBackground, HandOverTableDoesNotGrowIntoIt) {
  int64_t hand = 0;
  const int64_t fp = TableFalsePositives(BackgroundOptions().scene_frames, &hand);
  int64_t hand_off = 0;
  const int64_t fp_off = TableFalsePositives(0, &hand_off);
  std::printf(
      "table pixels grown into: %lld (scene evidence off: %lld), subject pixels %lld\n",
      static_cast<long long>(fp), static_cast<long long>(fp_off),
      static_cast<long long>(hand));
  EXPECT_GT(hand, 1000);
  EXPECT_LT(fp, hand / 100);
}

// A still subject hidden for a while by something moving in front of it
// (with invalid depth at the occluder's edges, as a Kinect gives) is
// foreground again once uncovered: the still mark belongs to the background
// surface and survives the occlusion.
TEST(MinimumBackground, StillSubjectFoundAgainAfterAnOcclusion) {
  const auto rig = MakeTestRig(320, 240);
  std::mt19937 rng(5);
  MinimumBackground bg(BackgroundOptions(), rig[0]);
  const Eigen::Vector3d person(0.1, -0.2, 0);
  const Eigen::Vector3d to_kinect =
      (rig[0].rgb_from_world.inverse().translation() - person).normalized();
  const Eigen::Vector3d across(-to_kinect.y(), to_kinect.x(), 0);
  ImageF depth;
  ImageU8 labels, mask;
  Score before, after;
  for (int f = 0; f < 130; ++f) {
    testing::TestScene scene = MakeScenario("tpose", f);
    if (f >= 50 && f < 80) {
      // A pole of the scene carried across, 0.6 m in front of the subject.
      const Eigen::Vector3d c =
          person + 0.6 * Eigen::Vector3d(to_kinect.x(), to_kinect.y(), 0).normalized() +
          across * (-0.7 + 1.4 * (f - 50) / 30.0);
      scene.capsules.push_back(
          {c + Eigen::Vector3d(0, 0, 0.5), c + Eigen::Vector3d(0, 0, 1.6), 0.07, 16 + 5});
    }
    RenderView(scene, rig[0], {}, &rng, &depth, &labels);
    bg.Apply(depth, &mask);
    // Score the still subject (subject 0) only.
    ImageU8 subject = labels;
    for (uint8_t& l : subject.data) l = l != 0 && l < 16;
    if (f >= 35 && f < 50) AddScore(depth, subject, mask, &before);
    if (f >= 95) AddScore(depth, subject, mask, &after);
  }
  std::printf("still subject recall before %.4f, after the occlusion %.4f\n",
              before.recall(), after.recall());
  EXPECT_GE(after.recall(), before.recall() - 0.01);
  EXPECT_GE(after.recall(), 0.95);
}

// The four-at-a-time pass gives the per-pixel pass's masks, statuses and
// background bit for bit: a walking subject, and pixels put exactly on (and
// one float step past) the margins that the two tests of "at the background"
// use, where a rounding difference would show.
TEST(MinimumBackground, VectorPassIsThePixelPass) {
  const auto rig = MakeTestRig(320, 240);
  std::mt19937 rng(6);
  BackgroundOptions scalar_options;
  scalar_options.vector_pass = false;
  MinimumBackground vec(BackgroundOptions(), rig[2]), ref(scalar_options, rig[2]);
  const BackgroundOptions& o = ref.options();
  const float k_margin = static_cast<float>(o.margin_sigmas * o.noise_coeff);
  const float min_margin = static_cast<float>(o.min_margin_m);
  ImageF depth;
  ImageU8 labels, mv, mr;
  int64_t vector_pixels = 0, edge_pixels = 0;
  for (int f = 0; f < 140; ++f) {
    RenderView(MakeScenario("walk", f), rig[2], {}, &rng, &depth, &labels);
    if (f >= 70) {
      const ImageF bg = ref.BackgroundDepth();
      // Every third block of four pixels, all four on one edge.
      for (size_t i = 0; i + 4 <= depth.data.size(); i += 12) {
        const int type = static_cast<int>((i / 12 + f) % 6);
        for (size_t j = i; j < i + 4; ++j) {
          const float b = bg.data[j];
          if (!(b > 0) || labels.data[j] != 0) continue;
          const float m = std::max(min_margin, k_margin * b * b);
          const float edges[6] = {b + m, b - m, std::nextafter(b + m, 10.f),
                                  std::nextafter(b - m, 0.f), b + (b - (b - m)),
                                  b - ((b + m) - b)};
          depth.data[j] = edges[type];
          ++edge_pixels;
        }
      }
    }
    vec.Apply(depth, &mv);
    ref.Apply(depth, &mr);
    ASSERT_EQ(mv.data, mr.data) << "mask, frame " << f;
    ASSERT_EQ(vec.last_status(), ref.last_status()) << "status, frame " << f;
    ASSERT_EQ(vec.BackgroundDepth().data, ref.BackgroundDepth().data) << "frame " << f;
    EXPECT_EQ(ref.last_vector_pixels(), 0);
    // The mean's cap (64 samples) settles a pixel.
    if (f >= 64) vector_pixels += vec.last_vector_pixels();
  }
  std::printf("pixels taken four at a time: %.1f%% of the frames after 64\n",
              100.0 * vector_pixels / (76.0 * 320 * 240));
  // The lanes carry a good part of the pass (settled walls and floor in
  // blocks without an edge pixel), or the comparison above proves little.
  EXPECT_GT(vector_pixels, 76 * 320 * 240 / 6);
  EXPECT_GT(edge_pixels, 10000);
}

TEST(MinimumBackground, PrecisionRecallTposeFromFirstFrame) {
  ExpectPrecisionRecall("tpose", 60);
}

TEST(MinimumBackground, PrecisionRecallWalking) { ExpectPrecisionRecall("walk", 60); }

}  // namespace
}  // namespace mkpose
