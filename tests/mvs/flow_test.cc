#include "mkpose/mvs/flow.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <opencv2/core.hpp>

#include "mkpose/util/error.h"
#include "texture.h"

namespace mkpose {
namespace {

constexpr int kW = 320, kH = 240;
const Eigen::Vector2f kStep(2.3f, -1.4f);  // texture motion per frame, px

// Pushes frames 0..n of the texture moving by kStep per frame.
void PushMoving(FlowChain* chain, int n) {
  for (int k = 0; k <= n; ++k)
    chain->Push(k, test::TexturedFrame(kW, kH, kStep.x() * k, kStep.y() * k));
}

struct Case {
  const char* algorithm;
  bool half;
};

class FlowChainAccuracy : public ::testing::TestWithParam<Case> {};

// A pixel moved along a 3-frame chain lands within 1 px of where the texture took it.
TEST_P(FlowChainAccuracy, ThreeFrameChainWithinOnePixel) {
  FlowOptions options;
  options.algorithm = GetParam().algorithm;
  options.half_resolution = GetParam().half;
  FlowChain chain(options);
  PushMoving(&chain, 3);
  ASSERT_EQ(chain.FlowFramesFrom(0), 3);
  double worst = 0, sum = 0;
  int n = 0;
  for (int v = 40; v < kH - 40; v += 13)
    for (int u = 40; u < kW - 40; u += 17) {
      Eigen::Vector2f uv(u, v);
      ASSERT_EQ(chain.Move(0, &uv), 3);
      const Eigen::Vector2f truth = Eigen::Vector2f(u, v) + 3 * kStep;
      const double e = (uv - truth).norm();
      worst = std::max(worst, e);
      sum += e;
      ++n;
    }
  EXPECT_GT(n, 50);
  // Full resolution: within 1 px; half resolution: within one of its pixels (2 px).
  const double tolerance = options.half_resolution ? 2.0 : 1.0;
  EXPECT_LT(worst, tolerance) << options.algorithm
                              << (options.half_resolution ? " half" : "");
  RecordProperty("mean_error_px", std::to_string(sum / n));
  RecordProperty("worst_error_px", std::to_string(worst));
  std::printf("%s%s: 3-frame chain error mean %.3f px, worst %.3f px\n",
              options.algorithm.c_str(),
              options.half_resolution ? " (half resolution)" : "", sum / n, worst);
  // From frame 2 only one flow frame is used.
  Eigen::Vector2f uv(160, 120);
  EXPECT_EQ(chain.Move(2, &uv), 1);
  EXPECT_LT((uv - Eigen::Vector2f(160, 120) - kStep).norm(), 1.0);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, FlowChainAccuracy,
                         ::testing::Values(Case{"dis", false}, Case{"farneback", false},
                                           Case{"dis", true}, Case{"farneback", true}));

TEST(FlowChain, BookkeepingAndLimits) {
  FlowOptions options;
  options.max_chain_frames = 3;
  FlowChain chain(options);
  EXPECT_EQ(chain.latest_frame(), -1);
  Eigen::Vector2f uv(10, 10);
  EXPECT_EQ(chain.Move(0, &uv), -1);
  PushMoving(&chain, 4);  // frames 0..4, only 2..4 kept
  EXPECT_EQ(chain.num_frames(), 3);
  EXPECT_FALSE(chain.Has(1));
  EXPECT_TRUE(chain.Has(2));
  EXPECT_EQ(chain.FlowFramesFrom(2), 2);
  EXPECT_EQ(chain.FlowFramesFrom(1), -1);
  chain.DropBefore(3);
  EXPECT_EQ(chain.FlowFramesFrom(3), 1);
  EXPECT_EQ(chain.latest_frame(), 4);
  // A pixel pushed out of the image is lost.
  Eigen::Vector2f edge(kW - 1.0f, 100);
  EXPECT_EQ(chain.Move(3, &edge), -1);
  // A non-increasing id restarts the chain.
  chain.Push(1, test::TexturedFrame(kW, kH, 0, 0));
  EXPECT_EQ(chain.num_frames(), 1);
  EXPECT_EQ(chain.FlowFramesFrom(1), 0);
  // Zero flow frames: the pixel stays.
  Eigen::Vector2f same(50, 60);
  EXPECT_EQ(chain.Move(1, &same), 0);
  EXPECT_EQ(same, Eigen::Vector2f(50, 60));
}

TEST(FlowChain, BadInput) {
  FlowOptions bad;
  bad.algorithm = "lucas-kanade";
  EXPECT_THROW(FlowChain{bad}, OptionError);
  bad = FlowOptions();
  bad.max_chain_frames = 1;
  EXPECT_THROW(FlowChain{bad}, OptionError);
  FlowChain chain(FlowOptions{});
  chain.Push(0, test::TexturedFrame(kW, kH, 0, 0));
  EXPECT_THROW(chain.Push(1, test::TexturedFrame(kW / 2, kH, 0, 0)),
               std::invalid_argument);
  EXPECT_THROW(chain.Push(1, ImageU8()), std::invalid_argument);
  ImageU8 two_channels(kW, kH, 2);
  EXPECT_THROW(chain.Push(1, two_channels), std::invalid_argument);
  EXPECT_THROW(chain.FlowImage(0), std::out_of_range);
}

TEST(FlowChain, RgbInputIsConvertedToGrey) {
  const ImageU8 a = test::TexturedFrame(kW, kH, 0, 0),
                b = test::TexturedFrame(kW, kH, 2, 1);
  auto rgb = [](const ImageU8& g) {
    ImageU8 out(g.width, g.height, 3);
    for (size_t i = 0; i < g.data.size(); ++i)
      for (int c = 0; c < 3; ++c) out.data[3 * i + c] = g.data[i];
    return out;
  };
  FlowChain grey_chain(FlowOptions{}), rgb_chain(FlowOptions{});
  grey_chain.Push(0, a);
  grey_chain.Push(1, b);
  rgb_chain.Push(0, rgb(a));
  rgb_chain.Push(1, rgb(b));
  EXPECT_EQ(grey_chain.FlowImage(0).data, rgb_chain.FlowImage(0).data);
}

// DESIGN.md: byte-identical output whatever the thread count, OpenCV's included.
TEST(FlowChain, IndependentOfThreadCount) {
  const int saved = cv::getNumThreads();
  cv::setNumThreads(4);
  // The setting is what DIS divides its work by, even where the backend runs fewer.
  ASSERT_EQ(cv::getNumThreads(), 4);
  for (const char* algorithm : {"dis", "dis-no-propagation", "farneback"}) {
    FlowOptions options;
    options.algorithm = std::string(algorithm).substr(0, 3) == "dis" ? "dis" : algorithm;
    options.dis_spatial_propagation = std::string(algorithm) == "dis";
    std::vector<std::vector<float>> results;
    for (int threads : {1, 2, 4}) {
      cv::setNumThreads(threads);
      FlowChain chain(options);
      PushMoving(&chain, 1);
      results.push_back(chain.FlowImage(0).data);
    }
    for (size_t i = 1; i < results.size(); ++i) {
      ASSERT_EQ(results[i].size(), results[0].size());
      EXPECT_EQ(0, std::memcmp(results[i].data(), results[0].data(),
                               results[0].size() * sizeof(float)))
          << algorithm << " differs with thread setting " << i;
    }
  }
  cv::setNumThreads(saved);
}

TEST(PushAll, SameResultWithOneOrSeveralThreads) {
  std::vector<ImageU8> frames0, frames1;
  for (int k = 0; k < 4; ++k) {
    frames0.push_back(test::TexturedFrame(kW, kH, 0, 0, 10 + k));
    frames1.push_back(test::TexturedFrame(kW, kH, 1.5 * k, -k, 10 + k));
  }
  std::vector<std::vector<float>> flows[2];
  for (int run = 0; run < 2; ++run) {
    std::vector<FlowChain> chains;
    for (int k = 0; k < 4; ++k) chains.emplace_back(FlowOptions{});
    std::vector<FlowChain*> ptrs;
    for (auto& c : chains) ptrs.push_back(&c);
    std::vector<const ImageU8*> g0, g1;
    for (int k = 0; k < 4; ++k) {
      g0.push_back(&frames0[k]);
      g1.push_back(&frames1[k]);
    }
    const int threads = run == 0 ? 1 : 3;
    PushAll(ptrs, 0, g0, threads);
    PushAll(ptrs, 1, g1, threads);
    for (auto& c : chains) flows[run].push_back(c.FlowImage(0).data);
  }
  EXPECT_EQ(flows[0], flows[1]);
  std::vector<FlowChain*> one;
  EXPECT_THROW(PushAll(one, 0, {nullptr}, 1), std::invalid_argument);
  FlowChain chain(FlowOptions{});
  EXPECT_THROW(PushAll({&chain}, 0, {nullptr}, 1), std::invalid_argument);
}

}  // namespace
}  // namespace mkpose

#include "mkpose/geometry/camera.h"

namespace mkpose {
namespace {

// mvs.flow.roi: the flow of a region moves the pixels in it as the whole
// image's flow does, and a pixel outside the region leaves the flow.
TEST(FlowChain, RegionOfInterestMovesLikeTheWholeImageAndDropsPixelsOutside) {
  constexpr int kFW = 640, kFH = 480;
  FlowOptions options;
  options.roi_margin_px = 16;
  FlowChain whole(options), region(options);
  // The region follows the texture (2.3, -1.4 px per frame), as the
  // foreground follows a subject.
  const PixelRect rois[3] = {{200, 150, 120, 160}, {202, 147, 123, 163}, {204, 145, 125, 165}};
  const PixelRect& roi0 = rois[0];
  for (int k = 0; k <= 2; ++k) {
    const ImageU8 frame = test::TexturedFrame(kFW, kFH, kStep.x() * k, kStep.y() * k);
    whole.Push(k, frame);
    region.Push(k, frame, &rois[k]);
  }
  // Inside both frames' regions: where the texture took it, as with the whole image.
  int inside = 0;
  for (int v = roi0.y + 10; v < roi0.y + roi0.height - 10; v += 11)
    for (int u = roi0.x + 10; u < roi0.x + roi0.width - 10; u += 13) {
      Eigen::Vector2f a(u, v), b(u, v);
      ASSERT_EQ(whole.Move(0, &a), 2);
      ASSERT_EQ(region.Move(0, &b), 2) << u << "," << v;
      const Eigen::Vector2f truth = Eigen::Vector2f(u, v) + 2 * kStep;
      EXPECT_LT((b - truth).norm(), 1.0) << u << "," << v;
      EXPECT_LT((b - a).norm(), 0.5) << u << "," << v;
      ++inside;
    }
  EXPECT_GT(inside, 50);
  // Far outside the grown union (the minimum region is 128x128 px): lost.
  Eigen::Vector2f far(30, 30);
  EXPECT_EQ(region.Move(0, &far), -1);
  Eigen::Vector2f far_whole(30, 30);
  EXPECT_EQ(whole.Move(0, &far_whole), 2);
  // The flow image is zero outside the region, and the texture's motion inside.
  const Image<float> f = region.FlowImage(1);
  ASSERT_EQ(f.width, kFW);
  EXPECT_EQ(f.data[2 * (30 * kFW + 30)], 0.f);
  const float* centre = f.row(220) + 2 * 280;
  EXPECT_NEAR(centre[0], kStep.x(), 0.5);
  EXPECT_NEAR(centre[1], kStep.y(), 0.5);
  // Nothing of interest in either frame: no pixel has a flow.
  FlowChain empty(options);
  const PixelRect none;
  empty.Push(0, test::TexturedFrame(kFW, kFH, 0, 0), &none);
  empty.Push(1, test::TexturedFrame(kFW, kFH, 1, 0), &none);
  Eigen::Vector2f centre_px(320, 240);
  EXPECT_EQ(empty.Move(0, &centre_px), -1);
  // The option off: the region is ignored.
  options.roi = false;
  FlowChain off(options);
  off.Push(0, test::TexturedFrame(kFW, kFH, 0, 0), &none);
  off.Push(1, test::TexturedFrame(kFW, kFH, 1, 0), &none);
  Eigen::Vector2f moved(320, 240);
  EXPECT_EQ(off.Move(0, &moved), 1);
  EXPECT_NEAR(moved.x(), 321.0f, 0.5f);
}

TEST(ProjectedBounds, BoundsTheProjectionsAndIgnoresPointsBehind) {
  CameraModel camera;
  camera.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
  camera.dist << 0.1, -0.2, 0.001, 0.001, 0.05;
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 50; ++i)
    points.emplace_back(-0.3f + 0.012f * i, 0.2f - 0.01f * i, 2.0f + 0.01f * i);
  points.emplace_back(0.f, 0.f, -1.f);  // behind the camera
  const PixelRect r = ProjectedBounds(points, camera, identity, 1);
  ASSERT_FALSE(r.empty());
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Eigen::Vector2d uv = camera.Project(points[i].cast<double>());
    EXPECT_GE(uv.x(), r.x);
    EXPECT_LE(uv.x(), r.x + r.width);
    EXPECT_GE(uv.y(), r.y);
    EXPECT_LE(uv.y(), r.y + r.height);
  }
  // Tight: within 2 px of the extreme projections.
  const Eigen::Vector2d first = camera.Project(points.front().cast<double>());
  EXPECT_NEAR(r.x, first.x(), 2.0);
  // A point far to the side (beyond the distortion's monotonic range) extends
  // the rectangle to that edge instead of folding back into the image.
  points.emplace_back(10.f, 0.f, 1.f);
  const PixelRect wide = ProjectedBounds(points, camera, identity, 1);
  EXPECT_EQ(wide.x + wide.width, camera.width);
  EXPECT_EQ(wide.x, r.x);
  // Nothing in front of the camera: empty.
  EXPECT_TRUE(ProjectedBounds({{0.f, 0.f, -2.f}}, camera, identity, 1).empty());
  EXPECT_TRUE(ProjectedBounds({}, camera, identity, 1).empty());
}

}  // namespace
}  // namespace mkpose
