#include "mkpose/mvs/vote.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mkpose/geometry/body.h"
#include "mkpose/util/error.h"
#include "texture.h"

namespace mkpose {
namespace {

constexpr int kW = 320, kH = 240;
constexpr double kF = 500;

CameraModel Pinhole() {
  CameraModel c;
  c.width = kW;
  c.height = kH;
  c.K << kF, 0, 159.5, 0, kF, 119.5, 0, 0, 1;
  return c;
}

// Camera 0 at the origin looking along +z; camera 1 at (-2, 0, 2) looking along
// +x. Both look at (0, 0, 2) from 2 m.
Eigen::Isometry3d CameraFromWorld(int k) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (k == 1) {
    T.linear() << 0, 0, -1, 0, 1, 0, 1, 0, 0;
    T.translation() << 2, 0, 2;
  }
  return T;
}

// Chains whose frames 0..n are one static texture: the flow is (about) zero and
// n flow frames are used.
struct Rig {
  std::vector<FlowChain> chains;
  std::vector<VoteCamera> cameras;
  Rig(int num_cameras, int n) {
    for (int k = 0; k < num_cameras; ++k) {
      chains.emplace_back(FlowOptions{});
      const ImageU8 frame = test::TexturedFrame(kW, kH, 0, 0, 7 + k);
      for (int f = 0; f <= n; ++f) chains.back().Push(f, frame);
    }
    for (int k = 0; k < num_cameras; ++k) {
      VoteCamera c;
      c.rgb = Pinhole();
      c.rgb_from_world = CameraFromWorld(k);
      c.flow = &chains[k];
      cameras.push_back(c);
    }
  }
};

// World point seen by camera 0 at pixel (u, v) and depth z.
Eigen::Vector3f AtPixel(double u, double v, double z) {
  return Eigen::Vector3f((u - 159.5) * z / kF, (v - 119.5) * z / kF, z);
}

TEST(PixelGrid, SameAnswerAsBruteForce) {
  std::mt19937 rng(3);
  auto uniform = [&](float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(rng() % 100000) / 100000.0f;
  };
  std::vector<Eigen::Vector2f> points;
  for (int i = 0; i < 2000; ++i)
    points.emplace_back(uniform(-0.5f, 639.4f), uniform(-0.5f, 479.4f));
  points.push_back(points[5]);  // an exact duplicate: the lower index wins
  for (int cell : {1, 4, 8, 32}) {
    const PixelGrid grid(points, 640, 480, cell);
    for (int q = 0; q < 500; ++q) {
      const Eigen::Vector2f query(uniform(-0.5f, 639.4f), uniform(-0.5f, 479.4f));
      const float radius = uniform(0, 30);
      int best = -1;
      float best_d2 = radius * radius;
      for (size_t j = 0; j < points.size(); ++j) {
        const float d2 = (points[j] - query).squaredNorm();
        if (d2 < best_d2 || (d2 == best_d2 && best < 0)) {
          best_d2 = d2;
          best = static_cast<int>(j);
        }
      }
      ASSERT_EQ(grid.Nearest(query, radius), best) << "cell " << cell << " query " << q;
    }
    EXPECT_EQ(grid.Nearest(points[5], 0.0f), 5);
  }
  EXPECT_EQ(PixelGrid({}, 640, 480, 8).Nearest({1, 1}, 100), -1);
}

TEST(MultiViewVoter, LabelsWhereViewsAgree) {
  for (int subject_index : {0, 1}) {
    SCOPED_TRACE(subject_index);
    // Two bars along x, 0.3 m apart in y: a left forearm above, a right forearm below.
    SubjectCapsules subject;
    subject.subject = subject_index;
    subject.capsules.push_back(
        Capsule({-0.3, -0.15, 2}, {0.3, -0.15, 2}, 0.05, kLForearm));
    subject.capsules.push_back(
        Capsule({-0.3, 0.15, 2}, {0.3, 0.15, 2}, 0.05, kRForearm));
    const std::vector<SubjectCapsules> posture = {subject};
    std::vector<Eigen::Vector3f> previous, current;
    std::vector<int> truth;
    for (int i = 0; i <= 30; ++i)
      for (float y : {-0.15f, 0.15f}) {
        previous.emplace_back(-0.3f + 0.02f * i, y, 2.0f);
        // The current blob moved by 1 cm: well inside the 15 px gate.
        current.emplace_back(-0.3f + 0.02f * i + 0.01f, y + 0.01f, 2.0f);
        truth.push_back(LabelOf(subject_index, y < 0 ? kLForearm : kRForearm));
      }
    const std::vector<int> labels = LabelPreviousPoints(previous, posture, {});
    ASSERT_EQ(labels, truth);
    Rig rig(2, 2);
    MultiViewVoter voter(VoteOptions{});
    voter.SetPrevious(rig.cameras, 0, 2, previous, labels, {}, posture);
    const VoteResult r = voter.Vote(current, {});
    EXPECT_EQ(r.labels, truth);
    // Each vote names the previous point whose label it is, one of the same
    // bar (camera 1, looking along the bars, may pick one a few cm along it).
    ASSERT_EQ(r.camera_votes.size(), 2 * current.size());
    ASSERT_EQ(r.camera_sources.size(), r.camera_votes.size());
    for (size_t v = 0; v < r.camera_votes.size(); ++v) {
      const int source = r.camera_sources[v];
      if (r.camera_votes[v] == 0) {
        EXPECT_EQ(source, -1) << v;
        continue;
      }
      ASSERT_GE(source, 0) << v;
      ASSERT_LT(source, static_cast<int>(previous.size())) << v;
      EXPECT_EQ(r.camera_votes[v], labels[source]) << v;
      EXPECT_EQ(truth[source], truth[v / 2]) << v;
      EXPECT_LT(std::abs(previous[source].y() - current[v / 2].y()), 0.05f) << v;
    }
    EXPECT_EQ(r.stats.points, static_cast<int>(current.size()));
    EXPECT_EQ(r.stats.unambiguous, r.stats.points);
    EXPECT_EQ(r.stats.tie + r.stats.fallback_3d + r.stats.unlabelled, 0);
    ASSERT_EQ(r.stats.cameras.size(), 2u);
    for (const CameraVoteStats& c : r.stats.cameras) {
      EXPECT_TRUE(c.has_flow);
      EXPECT_EQ(c.flow_frames, 2);
      EXPECT_DOUBLE_EQ(c.gate_px, 15 + 2 * 2);
    }
    // Camera 0 sees every point; camera 1 looks along the bars and its z-buffer
    // hides all but the nearest few, which still vote.
    EXPECT_EQ(r.stats.cameras[0].votes, r.stats.points);
    EXPECT_GT(r.stats.cameras[1].votes, 0);
    EXPECT_LT(r.stats.cameras[1].votes, r.stats.points / 2);
  }
}

// The paper's image-only vote (sec. 2.1), without the default depth gate
// (VoteOptions::max_depth_difference_m), which the scenes below defeat on
// purpose: their previous points lie 0.3 m behind the current ones.
VoteOptions ImageOnly() {
  VoteOptions o;
  o.max_depth_difference_m = 0;
  return o;
}

// The scene of the tie: current point p at (0, 0, 2); previous point a (left
// forearm) behind p on camera 0's ray, previous point b (right forearm) behind p
// on camera 1's ray. Camera 0 votes for a's segment, camera 1 for b's.
struct TieScene {
  Eigen::Vector3f p{0, 0, 2};
  std::vector<Eigen::Vector3f> previous = {{0, 0, 2.3f}, {0.3f, 0, 2}};
  std::vector<int> labels = {kLForearm, kRForearm};
};

// The two forearms' capsules of the tie scene: `closer`'s surface 5 cm from
// p, the other's 15 cm.
SubjectCapsules TieCapsules(int closer) {
  const double near_y = 0.10, far_y = 0.20;
  const double left_y = closer == kLForearm ? near_y : far_y;
  const double right_y = closer == kRForearm ? -near_y : -far_y;
  SubjectCapsules s;
  s.capsules.push_back(Capsule({-0.1, left_y, 2}, {0.1, left_y, 2}, 0.05, kLForearm));
  s.capsules.push_back(Capsule({-0.1, right_y, 2}, {0.1, right_y, 2}, 0.05, kRForearm));
  return s;
}

TEST(MultiViewVoter, TieGoesToTheClosestSegmentIn3D) {
  const TieScene scene;
  Rig rig(2, 1);
  for (int closer : {kLForearm, kRForearm}) {
    const SubjectCapsules s = TieCapsules(closer);
    MultiViewVoter voter(ImageOnly());
    voter.SetPrevious(rig.cameras, 0, 1, scene.previous, scene.labels, {}, {s});
    const VoteResult r = voter.Vote({scene.p}, {});
    EXPECT_EQ(r.stats.cameras[0].votes, 1);
    EXPECT_EQ(r.stats.cameras[1].votes, 1);
    EXPECT_EQ(r.outcome[0], VoteOutcome::kTie);
    EXPECT_EQ(r.stats.tie, 1);
    EXPECT_EQ(r.labels[0], closer);
  }
}

TEST(MultiViewVoter, DepthGateDropsMovedPointsAtAnotherDepth) {
  // a and b lie 0.3 m behind p on each camera's ray: image-only, both cameras
  // vote; with a 5 cm depth gate neither does (the 3D fallback labels p).
  const TieScene scene;
  Rig rig(2, 1);
  SubjectCapsules s;
  s.capsules.push_back(Capsule({-0.1, 0.10, 2}, {0.1, 0.10, 2}, 0.05, kLForearm));
  s.capsules.push_back(Capsule({-0.1, -0.20, 2}, {0.1, -0.20, 2}, 0.05, kRForearm));
  for (double gate : {0.0, 0.5, 0.05}) {
    VoteOptions options;
    options.max_depth_difference_m = gate;
    MultiViewVoter voter(options);
    voter.SetPrevious(rig.cameras, 0, 1, scene.previous, scene.labels, {}, {s});
    const VoteResult r = voter.Vote({scene.p}, {});
    const int expected = gate == 0.05 ? 0 : 1;
    EXPECT_EQ(r.stats.cameras[0].votes, expected) << gate;
    EXPECT_EQ(r.stats.cameras[1].votes, expected) << gate;
    EXPECT_EQ(r.outcome[0], gate == 0.05 ? VoteOutcome::kFallback3d : VoteOutcome::kTie)
        << gate;
    EXPECT_EQ(r.labels[0], kLForearm) << gate;
  }
}

TEST(MultiViewVoter, VoteExcessDropsVotesForFarCapsules) {
  // The tie scene: the closer capsule's surface 5 cm from p, the other's 15 cm.
  // Dropping votes for capsules more than 5 cm farther than the closest leaves
  // one vote: unambiguous; a 20 cm allowance keeps the tie.
  const TieScene scene;
  Rig rig(2, 1);
  for (int closer : {kLForearm, kRForearm}) {
    const SubjectCapsules s = TieCapsules(closer);
    for (double excess : {0.05, 0.2}) {
      VoteOptions options = ImageOnly();
      options.max_vote_excess_m = excess;
      MultiViewVoter voter(options);
      voter.SetPrevious(rig.cameras, 0, 1, scene.previous, scene.labels, {}, {s});
      const VoteResult r = voter.Vote({scene.p}, {});
      EXPECT_EQ(r.outcome[0],
                excess < 0.1 ? VoteOutcome::kUnambiguous : VoteOutcome::kTie)
          << excess;
      EXPECT_EQ(r.labels[0], closer) << excess;
    }
  }
  VoteOptions bad;
  bad.max_vote_excess_m = -1;
  EXPECT_THROW(MultiViewVoter{bad}, OptionError);
  bad = VoteOptions{};
  bad.max_depth_difference_m = -1;
  EXPECT_THROW(MultiViewVoter{bad}, OptionError);
}

// The tie scene seen by three cameras, camera 2 a copy of camera 0: two votes
// for a's segment (left forearm) against one for b's, while b's capsule is the
// closer one in 3D.
struct TwoToOne {
  const TieScene scene;
  Rig rig{3, 1};
  SubjectCapsules capsules;
  TwoToOne() {
    rig.cameras[2].rgb_from_world = CameraFromWorld(0);
    capsules.capsules.push_back(Capsule({-0.1, 0.5, 2}, {0.1, 0.5, 2}, 0.05, kLForearm));
    capsules.capsules.push_back(Capsule({-0.1, 0.1, 2}, {0.1, 0.1, 2}, 0.05, kRForearm));
  }
};

TEST(MultiViewVoter, MajorityBeatsTheCloserSegment) {
  // Camera 0 and a copy of it vote for a's segment, camera 1 for b's: two to one,
  // whatever the 3D distances.
  const TwoToOne t;
  const TieScene& scene = t.scene;
  const Rig& rig = t.rig;
  const SubjectCapsules& s = t.capsules;
  MultiViewVoter voter(ImageOnly());
  voter.SetPrevious(rig.cameras, 0, 1, scene.previous, scene.labels, {}, {s});
  const VoteResult r = voter.Vote({scene.p}, {});
  EXPECT_EQ(r.outcome[0], VoteOutcome::kUnambiguous);
  EXPECT_EQ(r.labels[0], kLForearm);
}

// mvs.contested_unlabelled: votes for segments neither the same nor adjacent
// (two forearms: a contact) leave the point unlabelled instead of letting the
// majority win; votes for adjacent segments are still a majority vote.
TEST(MultiViewVoter, ContestedVotesCanLeaveThePointUnlabelled) {
  const TwoToOne t;
  const TieScene& scene = t.scene;
  const Rig& rig = t.rig;
  const SubjectCapsules& s = t.capsules;
  for (bool on : {false, true}) {
    VoteOptions options = ImageOnly();
    options.contested_unlabelled = on;
    MultiViewVoter voter(options);
    voter.SetPrevious(rig.cameras, 0, 1, scene.previous, scene.labels, {}, {s});
    const VoteResult r = voter.Vote({scene.p}, {});
    EXPECT_EQ(r.outcome[0], on ? VoteOutcome::kUnlabelled : VoteOutcome::kUnambiguous);
    EXPECT_EQ(r.labels[0], on ? 0 : kLForearm);
    EXPECT_EQ(r.stats.unlabelled, on ? 1 : 0);
  }
  // The same votes for a forearm and its upper arm (adjacent): two to one.
  const std::vector<int> adjacent = {kLForearm, kLUpperArm};
  VoteOptions options = ImageOnly();
  options.contested_unlabelled = true;
  MultiViewVoter voter(options);
  voter.SetPrevious(rig.cameras, 0, 1, scene.previous, adjacent, {}, {s});
  const VoteResult r = voter.Vote({scene.p}, {});
  EXPECT_EQ(r.outcome[0], VoteOutcome::kUnambiguous);
  EXPECT_EQ(r.labels[0], kLForearm);
}

// The split flag and the labels carried to the next frame set
// (mvs.label.carried_votes = confident): a majority over a non-adjacent
// segment and a tie are not carried; a majority over an adjacent segment and
// a unanimous vote are.
TEST(MultiViewVoter, SplitVotesAndTiesAreNotConfident) {
  const TwoToOne t;
  const TieScene& scene = t.scene;
  const SubjectCapsules& s = t.capsules;
  struct Case {
    std::vector<int> labels;
    bool split;
    int confident;
  };
  for (const Case& c : {Case{{kLForearm, kRForearm}, true, 0},
                        Case{{kLForearm, kLUpperArm}, false, kLForearm},
                        Case{{kLForearm, kLForearm}, false, kLForearm}}) {
    SCOPED_TRACE(c.labels[1]);
    MultiViewVoter voter(ImageOnly());
    voter.SetPrevious(t.rig.cameras, 0, 1, scene.previous, c.labels, {}, {s});
    const VoteResult r = voter.Vote({scene.p}, {});
    ASSERT_EQ(r.split.size(), 1u);
    EXPECT_EQ(r.outcome[0], VoteOutcome::kUnambiguous);
    EXPECT_EQ(r.labels[0], kLForearm);
    EXPECT_EQ(r.split[0] != 0, c.split);
    EXPECT_EQ(ConfidentLabels(r), std::vector<int>{c.confident});
  }
  // One camera each (the tie scene): a tie, never carried.
  Rig two(2, 1);
  MultiViewVoter voter(ImageOnly());
  voter.SetPrevious(two.cameras, 0, 1, scene.previous, scene.labels, {}, {TieCapsules(kLForearm)});
  const VoteResult r = voter.Vote({scene.p}, {});
  EXPECT_EQ(r.outcome[0], VoteOutcome::kTie);
  EXPECT_NE(r.labels[0], 0);
  EXPECT_EQ(ConfidentLabels(r), std::vector<int>{0});
}

TEST(MultiViewVoter, NoVoteFallsBackToTheClosestSegmentWithinTheMaximumDistance) {
  const TieScene scene;
  Rig rig(2, 1);
  SubjectCapsules s;
  // Surface 5 cm below q = (0, 0.3, 2): within the default 10 cm.
  s.capsules.push_back(Capsule({-0.1, 0.4, 2}, {0.1, 0.4, 2}, 0.05, kLFoot));
  s.capsules.push_back(Capsule({-0.1, -0.5, 2}, {0.1, -0.5, 2}, 0.05, kHead));
  MultiViewVoter voter(VoteOptions{});
  voter.SetPrevious(rig.cameras, 0, 1, scene.previous, scene.labels, {}, {s});
  // q and r project 60 px or more from every moved point in both cameras; r is
  // 0.37 m from the nearest capsule's surface.
  const std::vector<Eigen::Vector3f> points = {{0, 0.3f, 2}, {-0.4f, -0.2f, 2.0f}};
  VoteResult r = voter.Vote(points, {});
  EXPECT_EQ(r.stats.cameras[0].votes + r.stats.cameras[1].votes, 0);
  EXPECT_EQ(r.outcome[0], VoteOutcome::kFallback3d);
  EXPECT_EQ(r.labels[0], kLFoot);
  EXPECT_EQ(r.outcome[1], VoteOutcome::kUnlabelled);
  EXPECT_EQ(r.labels[1], 0);
  EXPECT_EQ(r.stats.fallback_3d, 1);
  EXPECT_EQ(r.stats.unlabelled, 1);
  // A 3D fallback is no vote: not carried to the next frame set.
  EXPECT_EQ(ConfidentLabels(r), (std::vector<int>{0, 0}));
  // A maximum of 4 cm leaves q unlabelled too.
  VoteOptions tight;
  tight.max_fallback_distance_m = 0.04;
  MultiViewVoter tight_voter(tight);
  tight_voter.SetPrevious(rig.cameras, 0, 1, scene.previous, scene.labels, {}, {s});
  r = tight_voter.Vote(points, {});
  EXPECT_EQ(r.stats.unlabelled, 2);
}

TEST(MultiViewVoter, FlowGateIsSearchRadiusPlusTwoPixelsPerFrame) {
  const Eigen::Vector3f p = AtPixel(159.5, 119.5, 2);
  for (int frames : {1, 3}) {
    Rig rig(1, frames);
    // Precondition: the static chain moves nothing.
    Eigen::Vector2f c(159.5f, 119.5f);
    ASSERT_EQ(rig.chains[0].Move(0, &c), frames);
    ASSERT_LT((c - Eigen::Vector2f(159.5f, 119.5f)).norm(), 0.05f);
    const double gate = 15 + 2 * frames;
    for (double offset : {gate - 0.25, gate + 0.25, 20.0}) {
      MultiViewVoter voter(VoteOptions{});
      voter.SetPrevious(rig.cameras, 0, frames, {AtPixel(159.5 + offset, 119.5, 2)},
                        {kHead}, {}, {});
      const VoteResult r = voter.Vote({p}, {});
      const bool inside = offset <= gate;
      EXPECT_EQ(r.outcome[0],
                inside ? VoteOutcome::kUnambiguous : VoteOutcome::kUnlabelled)
          << frames << " frames, offset " << offset;
      EXPECT_EQ(r.labels[0], inside ? kHead : 0);
    }
  }
  // The options move the gate: radius 5 px + 1 px per frame, 1 frame.
  Rig rig(1, 1);
  VoteOptions small;
  small.search_radius_px = 5;
  small.px_per_flow_frame = 1;
  for (double offset : {5.75, 6.25}) {
    MultiViewVoter voter(small);
    voter.SetPrevious(rig.cameras, 0, 1, {AtPixel(159.5 + offset, 119.5, 2)}, {kHead}, {},
                      {});
    EXPECT_EQ(voter.Vote({p}, {}).labels[0], offset < 6 ? kHead : 0);
  }
}

TEST(MultiViewVoter, CamerasWithoutFlowOrViewDoNotVote) {
  const Eigen::Vector3f p = AtPixel(159.5, 119.5, 2);
  Rig rig(1, 1);
  // The chain does not hold frame 5: no flow.
  MultiViewVoter voter(VoteOptions{});
  voter.SetPrevious(rig.cameras, 5, 1, {p}, {kHead}, {}, {});
  VoteResult r = voter.Vote({p}, {});
  EXPECT_FALSE(r.stats.cameras[0].has_flow);
  EXPECT_EQ(r.stats.unlabelled, 1);
  // The chain's latest frame is not the current frame: no flow either.
  voter.SetPrevious(rig.cameras, 0, 2, {p}, {kHead}, {}, {});
  EXPECT_FALSE(voter.Vote({p}, {}).stats.cameras[0].has_flow);
  // No chain at all.
  std::vector<VoteCamera> no_chain = rig.cameras;
  no_chain[0].flow = nullptr;
  voter.SetPrevious(no_chain, 0, 1, {p}, {kHead}, {}, {});
  EXPECT_EQ(voter.Vote({p}, {}).stats.unlabelled, 1);
  // A current point outside the image (or behind the camera) gets no vote.
  voter.SetPrevious(rig.cameras, 0, 1, {p}, {kHead}, {}, {});
  const float nan = std::nanf("");
  r = voter.Vote({AtPixel(400, 119.5, 2), Eigen::Vector3f(0, 0, -2), p, {nan, 0, 2}}, {});
  EXPECT_EQ(r.stats.cameras[0].current_visible, 1);
  EXPECT_EQ(r.labels, (std::vector<int>{0, 0, kHead, 0}));
  // A NaN previous point is not moved either.
  voter.SetPrevious(rig.cameras, 0, 1, {p, {nan, nan, nan}}, {kHead, kTorso}, {}, {});
  EXPECT_EQ(voter.Vote({p}, {}).stats.cameras[0].previous_moved, 1);
}

TEST(VoteOutcome, Names) {
  EXPECT_STREQ(ToString(VoteOutcome::kUnambiguous), "unambiguous");
  EXPECT_STREQ(ToString(VoteOutcome::kTie), "tie");
  EXPECT_STREQ(ToString(VoteOutcome::kFallback3d), "fallback_3d");
  EXPECT_STREQ(ToString(VoteOutcome::kUnlabelled), "unlabelled");
}

TEST(MultiViewVoter, BadInput) {
  VoteOptions bad;
  bad.search_radius_px = -1;
  EXPECT_THROW(MultiViewVoter{bad}, OptionError);
  Rig rig(1, 1);
  MultiViewVoter voter(VoteOptions{});
  EXPECT_THROW(voter.SetPrevious(rig.cameras, 0, 1, {{0, 0, 2}}, {}, {}, {}),
               std::invalid_argument);
  std::vector<VoteCamera> wrong_size = rig.cameras;
  wrong_size[0].rgb.width = 640;
  EXPECT_THROW(voter.SetPrevious(wrong_size, 0, 1, {{0, 0, 2}}, {kHead}, {}, {}),
               std::invalid_argument);
}

TEST(VisibleInCamera, ZBufferOwnViewAndDepthImage) {
  VoteCamera cam;
  cam.rgb = Pinhole();
  cam.ir = Pinhole();
  const std::vector<Eigen::Vector3f> points = {
      AtPixel(100, 100, 2.0), AtPixel(100, 100, 2.3), AtPixel(101, 100, 2.03),
      AtPixel(200, 50, 3.0)};
  const VoteOptions o;
  // z-buffer: the point 0.3 m behind another on the same ray is hidden; 3 cm is not.
  EXPECT_EQ(VisibleInCamera(points, {}, 0, cam, nullptr, o),
            (std::vector<uint8_t>{1, 0, 1, 1}));
  // In its own view a point is always visible.
  EXPECT_EQ(VisibleInCamera(points, {-1, 0, -1, -1}, 0, cam, nullptr, o),
            (std::vector<uint8_t>{1, 1, 1, 1}));
  EXPECT_EQ(VisibleInCamera(points, {-1, 1, -1, -1}, 0, cam, nullptr, o),
            (std::vector<uint8_t>{1, 0, 1, 1}));
  // Depth image: a surface at 2.0 m everywhere but an invalid pixel at (200, 50).
  ImageF depth(kW, kH, 1, 2.0f);
  depth.at(200, 50) = 0;
  EXPECT_EQ(VisibleInCamera(points, {}, 0, cam, &depth, o),
            (std::vector<uint8_t>{1, 0, 1, 1}));
  // Off: whatever projects into the image.
  VoteOptions off;
  off.visibility_test = false;
  EXPECT_EQ(VisibleInCamera(points, {}, 0, cam, &depth, off),
            (std::vector<uint8_t>{1, 1, 1, 1}));
}

TEST(MultiViewVoter, HiddenPreviousPointsAreNotMoved) {
  // Previous: a hand point in front of a torso point on camera 0's ray. Only
  // the hand is visible, so a current point there gets the hand's vote even
  // though the torso's previous point projects to the same pixel.
  Rig rig(1, 1);
  const std::vector<Eigen::Vector3f> previous = {AtPixel(150, 120, 2.3),
                                                 AtPixel(150, 120, 2.0)};
  MultiViewVoter voter(VoteOptions{});
  voter.SetPrevious(rig.cameras, 0, 1, previous, {kTorso, kRHand}, {}, {});
  VoteResult r = voter.Vote({AtPixel(151, 120, 2.0)}, {});
  EXPECT_EQ(r.stats.cameras[0].previous_moved, 1);
  EXPECT_EQ(r.labels[0], kRHand);
}

TEST(MultiViewVoter, DepthImagesDecideVisibility) {
  // The same as above with depth images instead of the z-buffer: the previous
  // depth image shows a surface at 2.0 m, so the torso point at 2.3 m is hidden;
  // the current depth image hides a current point 0.3 m behind its surface.
  Rig rig(1, 1);
  ImageF previous_depth(kW, kH, 1, 2.0f), current_depth(kW, kH, 1, 2.0f);
  rig.cameras[0].ir = Pinhole();
  rig.cameras[0].depth_previous = &previous_depth;
  rig.cameras[0].depth_current = &current_depth;
  const std::vector<Eigen::Vector3f> previous = {AtPixel(150, 120, 2.3),
                                                 AtPixel(160, 120, 2.0)};
  MultiViewVoter voter(ImageOnly());
  // Views unknown: every point is tested against the depth images.
  voter.SetPrevious(rig.cameras, 0, 1, previous, {kTorso, kRHand}, {}, {});
  const std::vector<Eigen::Vector3f> current = {AtPixel(151, 120, 2.0),
                                                AtPixel(161, 120, 2.3)};
  VoteResult r = voter.Vote(current, {});
  EXPECT_EQ(r.stats.cameras[0].previous_moved, 1);
  EXPECT_EQ(r.stats.cameras[0].current_visible, 1);
  // The hidden torso point 1 px away is not a candidate; the hand 9 px away is.
  EXPECT_EQ(r.labels, (std::vector<int>{kRHand, 0}));
  // In its own view the second point is seen whatever the depth image says.
  r = voter.Vote(current, {-1, 0});
  EXPECT_EQ(r.labels, (std::vector<int>{kRHand, kRHand}));
}


TEST(MultiViewVoter, ReusedProjectionsOfTheLastVote) {
  // Frame 1's vote projects its current points; frame 2's SetPrevious of those
  // same points may take them instead of projecting again, with the same answer.
  Rig rig(1, 1);
  ImageF depth1(kW, kH, 1, 2.0f), depth2(kW, kH, 1, 2.0f);
  rig.cameras[0].ir = Pinhole();
  const std::vector<Eigen::Vector3f> p0 = {AtPixel(150, 120, 2.0), AtPixel(170, 120, 2.0)};
  const std::vector<Eigen::Vector3f> p1 = {AtPixel(151, 120, 2.0), AtPixel(171, 120, 2.3)};
  const std::vector<Eigen::Vector3f> p2 = {AtPixel(152, 120, 2.0), AtPixel(172, 120, 2.3)};
  MultiViewVoter voter(ImageOnly());
  std::vector<VoteCamera> at1 = rig.cameras, at2 = rig.cameras;
  at1[0].depth_current = &depth1;
  at2[0].depth_previous = &depth1;
  at2[0].depth_current = &depth2;
  voter.SetPrevious(at1, 0, 1, p0, {kTorso, kRHand}, {}, {});
  const VoteResult r1 = voter.Vote(p1, {});
  ASSERT_EQ(r1.projections.size(), 1u);
  EXPECT_TRUE(r1.projections[0].valid);
  EXPECT_TRUE(r1.projections[0].depth_test);
  EXPECT_EQ(r1.projections[0].visible, (std::vector<uint8_t>{1, 0}));  // 0.3 m behind
  rig.chains[0].Push(2, test::TexturedFrame(kW, kH, 0, 0, 7));
  auto second = [&](const std::vector<CameraProjections>* reuse) {
    voter.SetPrevious(at2, 1, 2, p1, {kTorso, kRHand}, {}, {}, reuse);
    return voter.Vote(p2, {});
  };
  const VoteResult fresh = second(nullptr);
  const VoteResult reused = second(&r1.projections);
  EXPECT_EQ(reused.labels, fresh.labels);
  EXPECT_EQ(reused.outcome, fresh.outcome);
  EXPECT_EQ(reused.stats.cameras[0].previous_moved, fresh.stats.cameras[0].previous_moved);
  EXPECT_EQ(fresh.stats.cameras[0].previous_moved, 1);
  // The entry is taken when it fits: with every point marked hidden nothing moves.
  std::vector<CameraProjections> hidden = r1.projections;
  hidden[0].visible.assign(2, 0);
  EXPECT_EQ(second(&hidden).stats.cameras[0].previous_moved, 0);
  // ... and ignored when its visibility came from the z-buffer while a depth
  // image is there now, or when it is of another point set.
  hidden[0].depth_test = false;
  EXPECT_EQ(second(&hidden).stats.cameras[0].previous_moved, 1);
  hidden[0].depth_test = true;
  hidden[0].visible.assign(3, 0);
  hidden[0].points.resize(3);
  EXPECT_EQ(second(&hidden).stats.cameras[0].previous_moved, 1);
}

}  // namespace
}  // namespace mkpose
