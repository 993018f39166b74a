#include "mkpose/cloud/blobs.h"

#include <gtest/gtest.h>

#include <random>

#include "mkpose/util/error.h"
#include "mkpose/util/options.h"
#include "scene_testlib.h"

namespace mkpose {
namespace {

// Points on the surface of an axis-aligned box.
std::vector<Eigen::Vector3f> BoxSurface(const Eigen::Vector3f& lo,
                                        const Eigen::Vector3f& hi, int n,
                                        std::mt19937* rng) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f q =
        lo + (hi - lo).cwiseProduct(Eigen::Vector3f(u(*rng), u(*rng), u(*rng)));
    const int face = i % 6;
    q[face / 2] = face % 2 ? hi[face / 2] : lo[face / 2];
    p.push_back(q);
  }
  return p;
}

// Points on the surface of a capsule person (the test scene's body).
std::vector<Eigen::Vector3f> PersonSurface(const testing::PersonPose& pose, int n,
                                           std::mt19937* rng) {
  testing::TestScene scene;
  testing::AddPerson(pose, 0, &scene);
  std::normal_distribution<float> g(0.f, 1.f);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::Vector3f> p;
  while (static_cast<int>(p.size()) < n) {
    for (const auto& c : scene.capsules) {
      const Eigen::Vector3f axis = (c.a + u(*rng) * (c.b - c.a)).cast<float>();
      const Eigen::Vector3f dir = Eigen::Vector3f(g(*rng), g(*rng), g(*rng)).normalized();
      p.push_back(axis + static_cast<float>(c.radius) * dir);
    }
  }
  return p;
}

TEST(BlobFeatures, BoxAxesAndHullVolume) {
  std::mt19937 rng(1);
  const auto p = BoxSurface({0, 0, 0}, {2.f, 1.f, 0.5f}, 6000, &rng);
  const BlobFeatures f = ComputeBlobFeatures(p, {});
  EXPECT_EQ(f.num_points, 6000);
  EXPECT_NEAR(f.axis_lengths_m[0], 2.0, 0.03);  // sampled axes tilt a little
  EXPECT_NEAR(f.axis_lengths_m[1], 1.0, 0.03);
  EXPECT_NEAR(f.axis_lengths_m[2], 0.5, 0.03);
  EXPECT_NEAR(std::abs(f.axes(0, 0)), 1.0, 1e-3);  // major axis along x
  EXPECT_NEAR(f.hull_volume_m3, 1.0, 0.02);
  EXPECT_NEAR(ConvexHullVolumePcl(p), f.hull_volume_m3, 1e-9);
  EXPECT_NEAR(f.centroid.x(), 1.0, 0.02);
  // A subset by indices, and degenerate inputs.
  const BlobFeatures g = ComputeBlobFeatures(p, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  EXPECT_EQ(g.num_points, 12);
  EXPECT_EQ(ComputeBlobFeatures(p, {0, 1, 2}).hull_volume_m3, 0.0);
  std::vector<Eigen::Vector3f> flat;
  for (int i = 0; i < 50; ++i) flat.emplace_back(i * 0.01f, (i % 7) * 0.01f, 1.f);
  EXPECT_EQ(ComputeBlobFeatures(flat, {}).hull_volume_m3, 0.0);
}

TEST(BlobFeatures, PersonInHumanRangesBoxIsTooFull) {
  std::mt19937 rng(2);
  testing::PersonPose pose;
  const auto person = PersonSurface(pose, 3000, &rng);
  const BlobFeatures f = ComputeBlobFeatures(person, {});
  const BlobTrackerOptions o;
  EXPECT_GT(f.axis_lengths_m[0], o.human_min_major_m);
  EXPECT_LT(f.axis_lengths_m[0], o.human_max_major_m);
  EXPECT_GT(f.axis_lengths_m[2], o.human_min_minor_m);
  const double fill = f.hull_volume_m3 / f.axis_lengths_m.prod();
  EXPECT_LT(fill, o.human_max_fill);
  const auto cabinet = BoxSurface({0, 0, 0}, {0.5f, 0.8f, 1.8f}, 3000, &rng);
  const BlobFeatures c = ComputeBlobFeatures(cabinet, {});
  EXPECT_GT(c.hull_volume_m3 / c.axis_lengths_m.prod(), o.human_max_fill);
}

// A person walking along x (cluster 0) and a cabinet (cluster 1).
void PersonAndCabinet(double x, int person_points, int cabinet_points, std::mt19937* rng,
                      std::vector<Eigen::Vector3f>* points, Clusters* clusters) {
  testing::PersonPose pose;
  pose.root = {x, -0.5, 0};
  *points = PersonSurface(pose, person_points, rng);
  auto cabinet = BoxSurface({-2.3f, 0.5f, 0}, {-1.8f, 1.3f, 1.8f}, cabinet_points, rng);
  const int person_n = static_cast<int>(points->size());
  points->insert(points->end(), cabinet.begin(), cabinet.end());
  clusters->assign(2, {});
  for (int i = 0; i < static_cast<int>(points->size()); ++i)
    (*clusters)[i < person_n ? 0 : 1].push_back(i);
}

TEST(BlobTracker, PersonBecomesHumanCabinetNever) {
  std::mt19937 rng(3);
  BlobTracker tracker{BlobTrackerOptions()};
  int first_human = -1;
  for (int f = 0; f < 30; ++f) {
    std::vector<Eigen::Vector3f> points;
    Clusters clusters;
    PersonAndCabinet(0.01 * f, 2500, 2500, &rng, &points, &clusters);
    const auto& blobs = tracker.Update(points, clusters);
    ASSERT_EQ(blobs.size(), 2u);
    EXPECT_EQ(blobs[0].track_id, 1);
    EXPECT_EQ(blobs[1].track_id, 2);
    EXPECT_FALSE(blobs[1].human) << "frame " << f;
    if (blobs[0].human && first_human < 0) first_human = f;
  }
  EXPECT_EQ(first_human, BlobTrackerOptions().stable_frames - 1);
  EXPECT_EQ(tracker.num_humans(), 1);
}

// Features made beforehand (the pipeline makes them on whichever thread has
// time) track exactly as the tracker's own; a count that does not match the
// clusters is refused.
TEST(BlobTracker, GivenFeaturesTrackAsItsOwn) {
  std::mt19937 rng(4);
  BlobTracker own{BlobTrackerOptions()}, given{BlobTrackerOptions()};
  for (int f = 0; f < 20; ++f) {
    std::vector<Eigen::Vector3f> points;
    Clusters clusters;
    PersonAndCabinet(0.02 * f, 2000, 1500, &rng, &points, &clusters);
    std::vector<BlobFeatures> features;
    for (const auto& c : clusters) features.push_back(ComputeBlobFeatures(points, c, true));
    const auto& a = own.Update(points, clusters);
    const auto& b = given.Update(points, clusters, &features);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].track_id, b[k].track_id) << "frame " << f;
      EXPECT_EQ(a[k].human, b[k].human) << "frame " << f;
      EXPECT_EQ(a[k].features.hull_volume_m3, b[k].features.hull_volume_m3);
    }
  }
  EXPECT_EQ(given.num_humans(), 1);
  const std::vector<BlobFeatures> one(1);
  EXPECT_THROW(given.Update({{0, 0, 0}}, {{0}, {0}}, &one), std::invalid_argument);
}

TEST(BlobTracker, TracksDieAfterMaxMissed) {
  BlobTrackerOptions o;
  o.max_missed = 2;
  BlobTracker tracker(o);
  std::vector<Eigen::Vector3f> p = {{0, 0, 0}, {0, 0, 0.1f}, {0.1f, 0, 0}, {0, 0.1f, 0}};
  tracker.Update(p, {{0, 1, 2, 3}});
  EXPECT_EQ(tracker.tracks().size(), 1u);
  for (int f = 0; f < 2; ++f) tracker.Update(p, {});
  EXPECT_EQ(tracker.tracks().size(), 1u);
  tracker.Update(p, {});
  EXPECT_TRUE(tracker.tracks().empty());
  const auto& b = tracker.Update(p, {{0, 1, 2, 3}});
  EXPECT_EQ(b[0].track_id, 2);  // a new track, a new id
}

TEST(BlobTrackerOptions, ChecksAndRegisters) {
  BlobTrackerOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.human_max_top_m = 0.5;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THROW(BlobTracker{o}, OptionError);
  OptionRegistry r;
  BlobTrackerOptions p;
  p.Register(&r, "cloud.blobs");
  r.Set("cloud.blobs.stable_frames", "9");
  EXPECT_EQ(p.stable_frames, 9);
}

}  // namespace
}  // namespace mkpose
