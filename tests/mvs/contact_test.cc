// The paper's case end to end at the stage level: a right arm swinging in
// against the pelvis (a self-contact, sec. 1), rendered as textured images in
// two Kinect-like cameras; the previous posture labels the previous blob, the
// flow carries the labels to the current blob, the votes label it and the
// refined graph drops the invalid hand/forearm-pelvis edges (sec. 2.1, 2.2).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mkpose/geometry/body.h"
#include "mkpose/mvs/mvs.h"
#include "texture.h"

namespace mkpose {
namespace {

constexpr int kW = 640, kH = 480;
constexpr double kPi = 3.14159265358979323846;

// Pelvis, torso, right arm at abduction `theta` (radians from hanging), head.
std::vector<Capsule> Pose(double theta) {
  const Eigen::Vector3d shoulder(-0.2, 0, 1.42);
  const Eigen::Vector3d dir(-std::sin(theta), 0, -std::cos(theta));
  const Eigen::Vector3d elbow = shoulder + 0.28 * dir, wrist = elbow + 0.25 * dir;
  return {Capsule({0, 0, 0.90}, {0, 0, 1.05}, 0.14, kPelvis),
          Capsule({0, 0, 1.12}, {0, 0, 1.40}, 0.15, kTorso),
          Capsule({0, 0, 1.58}, {0, 0, 1.70}, 0.10, kHead),
          Capsule(shoulder, elbow - 0.02 * dir, 0.05, kRUpperArm),
          Capsule(elbow, wrist - 0.02 * dir, 0.04, kRForearm),
          Capsule(wrist, wrist + 0.10 * dir, 0.04, kRHand)};
}

struct SurfacePoint {
  Eigen::Vector3f p;
  int label;
  float intensity;
};

// Points on the side surfaces at 0.97 of the capsules' radii (the fitted
// capsules slightly enclose the body), `spacing` apart, textured in the
// segment's own surface coordinates so the texture moves with the segment.
std::vector<SurfacePoint> Surface(const std::vector<Capsule>& body, double spacing) {
  std::vector<SurfacePoint> out;
  for (const Capsule& c : body) {
    const Eigen::Vector3d axis = (c.b - c.a).normalized();
    // A frame that turns with the segment in the x-z plane: u is in that plane.
    const Eigen::Vector3d w(0, 1, 0);
    const Eigen::Vector3d u = w.cross(axis).normalized();
    const double r = 0.97 * c.radius, len = (c.b - c.a).norm();
    const int nl = std::max(1, static_cast<int>(len / spacing));
    const int nr = std::max(8, static_cast<int>(2 * kPi * r / spacing));
    for (int i = 0; i <= nl; ++i)
      for (int j = 0; j < nr; ++j) {
        const double a = 2 * kPi * j / nr, s = len * i / nl;
        const Eigen::Vector3d p =
            c.a + axis * s + r * (std::cos(a) * u + std::sin(a) * w);
        out.push_back(
            {p.cast<float>(), c.segment,
             static_cast<float>(test::Texture(400 * s, 400 * r * a, 5 + c.segment))});
      }
  }
  return out;
}

VoteCamera Kinect(const Eigen::Vector3d& eye) {
  VoteCamera c;
  c.rgb.width = kW;
  c.rgb.height = kH;
  c.rgb.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
  const Eigen::Vector3d z = (Eigen::Vector3d(0, 0, 1.1) - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d(0, 0, 1)).normalized();
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = z.cross(x);
  R.row(2) = z;
  c.rgb_from_world.linear() = R;
  c.rgb_from_world.translation() = -R * eye;
  return c;
}

// A grey image of the body over a static textured wall, and its depth buffer.
ImageU8 Render(const VoteCamera& cam, const std::vector<SurfacePoint>& dense,
               ImageF* depth) {
  ImageU8 img(kW, kH, 1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u)
      img.at(u, v) = static_cast<uint8_t>(test::Texture(u, v, 99) * 0.6);
  *depth = ImageF(kW, kH, 1, std::numeric_limits<float>::infinity());
  for (const SurfacePoint& sp : dense) {
    const Eigen::Vector3d pc = cam.rgb_from_world * sp.p.cast<double>();
    const Eigen::Vector2d uv = cam.rgb.Project(pc);
    const int u0 = static_cast<int>(std::lround(uv.x())),
              v0 = static_cast<int>(std::lround(uv.y()));
    for (int dv = 0; dv < 2; ++dv)
      for (int du = 0; du < 2; ++du) {
        const int u = u0 + du, v = v0 + dv;
        if (u < 0 || v < 0 || u >= kW || v >= kH || !(pc.z() < depth->at(u, v))) continue;
        depth->at(u, v) = static_cast<float>(pc.z());
        img.at(u, v) = static_cast<uint8_t>(std::clamp(sp.intensity, 0.0f, 255.0f));
      }
  }
  return img;
}

// The blob: the 2 cm samples that some camera sees (within 1.5 cm of its depth
// buffer), with the first such camera as their view, as a merged Kinect cloud.
void Blob(const std::vector<SurfacePoint>& samples, const std::vector<VoteCamera>& cams,
          const std::vector<ImageF>& depths, std::vector<Eigen::Vector3f>* points,
          std::vector<int>* truth, std::vector<int>* views) {
  for (const SurfacePoint& sp : samples)
    for (size_t k = 0; k < cams.size(); ++k) {
      const Eigen::Vector3d pc = cams[k].rgb_from_world * sp.p.cast<double>();
      const Eigen::Vector2d uv = cams[k].rgb.Project(pc);
      const int u = static_cast<int>(std::lround(uv.x())),
                v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= kW || v >= kH) continue;
      if (pc.z() > depths[k].at(u, v) + 0.015) continue;
      points->push_back(sp.p);
      truth->push_back(sp.label);
      views->push_back(static_cast<int>(k));
      break;
    }
}

struct ContactResult {
  LabelAgreement labels;
  VoteStats vote;
  EdgeValidity naive, refined;
  EdgeValidity paper;  // sec. 2.2's rules alone (mvs.refine.contact_fraction = 0)
};

// The arm swings in by `step_deg` per frame over `frames` flow frames, ending
// at -2 degrees, against the pelvis (0.5-1 cm gaps along the forearm and hand).
// Four Kinects around the subject, approximately orthogonal as in sec. 2.
ContactResult RunContact(int frames, double step_deg, const FlowOptions& flow) {
  auto theta = [&](int f) { return (-2.0 + step_deg * (frames - f)) * kPi / 180; };
  const std::vector<VoteCamera> base = {
      Kinect({0.3, -2.5, 1.3}), Kinect({-2.5, 0.4, 1.3}), Kinect({-0.3, 2.5, 1.3}),
      Kinect({2.5, -0.4, 1.3})};
  std::vector<FlowChain> chains;
  for (size_t k = 0; k < base.size(); ++k) chains.emplace_back(flow);
  std::vector<std::vector<ImageF>> depths(frames + 1, std::vector<ImageF>(base.size()));
  for (int f = 0; f <= frames; ++f) {
    const std::vector<SurfacePoint> dense = Surface(Pose(theta(f)), 0.003);
    for (size_t k = 0; k < base.size(); ++k)
      chains[k].Push(f, Render(base[k], dense, &depths[f][k]));
  }
  std::vector<VoteCamera> cams = base;
  for (size_t k = 0; k < cams.size(); ++k) cams[k].flow = &chains[k];

  std::vector<Eigen::Vector3f> prev, cur;
  std::vector<int> prev_truth, cur_truth, prev_views, cur_views;
  Blob(Surface(Pose(theta(0)), 0.02), cams, depths[0], &prev, &prev_truth, &prev_views);
  Blob(Surface(Pose(theta(frames)), 0.02), cams, depths[frames], &cur, &cur_truth,
       &cur_views);

  SubjectCapsules posture;
  posture.capsules = Pose(theta(0));  // the previous posture, well fitted
  const MvsOptions options;
  const std::vector<int> prev_labels =
      LabelPreviousPoints(prev, {posture}, options.label);
  // The capsules enclose the body: every previous point gets its own segment.
  EXPECT_EQ(CompareLabels(prev_labels, prev_truth).correct,
            static_cast<int64_t>(prev.size()));

  MultiViewVoter voter(options.vote);
  voter.SetPrevious(cams, 0, frames, prev, prev_labels, prev_views, {posture});
  const VoteResult vote = voter.Vote(cur, cur_views);
  Graph naive;
  const Graph refined = BuildRefinedGraph(cur, vote.labels, GraphOptions{},
                                          options.refine, nullptr, &naive);
  RefineOptions paper = options.refine;
  paper.contact_fraction = 0;
  ContactResult r{CompareLabels(vote.labels, cur_truth), vote.stats,
                  CountEdgeValidity(naive, cur_truth),
                  CountEdgeValidity(refined, cur_truth),
                  CountEdgeValidity(RefineGraph(naive, vote.labels, paper), cur_truth)};
  std::printf(
      "contact, %d x %.0f deg: %zu points, labels %.1f%% right (%d unambiguous, %d tie, "
      "%d "
      "fallback, %d unlabelled); naive %lld edges (%lld invalid), refined %lld (%lld "
      "invalid), "
      "valid kept %.1f%%; rules only: %lld invalid, valid kept %.1f%%\n",
      frames, step_deg, cur.size(), 100.0 * r.labels.correct / r.labels.known,
      vote.stats.unambiguous, vote.stats.tie, vote.stats.fallback_3d,
      vote.stats.unlabelled, static_cast<long long>(r.naive.edges),
      static_cast<long long>(r.naive.invalid), static_cast<long long>(r.refined.edges),
      static_cast<long long>(r.refined.invalid), 100.0 * r.refined.valid / r.naive.valid,
      static_cast<long long>(r.paper.invalid), 100.0 * r.paper.valid / r.naive.valid);
  return r;
}

// The contact band (the default mvs.refine.contact_fraction / contact_edges)
// cuts most of what the rules leave of the invalid edges, at the price of the
// edges inside the band along the contact: here the forearm and hand lie
// along the pelvis (a 35 cm strip of this 1465-point blob, 2 cm samples with
// ~20 neighbours each), a larger share of the edges than on a whole body
// (>= 95% kept on the synthetic sequences); 87% bounds a band one or two
// samples wide on each side (the 3-frame chain below: 87.6% at the default
// contact_fraction 0.08, which makes the band a little wider than 0.1, the
// default before, under which it kept more than 88%).
void ExpectContactBandHelps(const ContactResult& r) {
  EXPECT_LE(r.refined.invalid, r.paper.invalid);
  EXPECT_LE(r.refined.invalid, 0.1 * r.naive.invalid);
  EXPECT_GE(r.refined.valid, 0.87 * r.naive.valid);
}

// One flow frame (the previous frame set's posture, 4 degrees = 3.7 cm at the
// wrist): issue 6's figures for hand_on_hip hold at the stage level.
TEST(MvsContact, OneFlowFrameMeetsTheIssueFigures) {
  const ContactResult r = RunContact(1, 4, FlowOptions{});
  ASSERT_GT(r.naive.invalid, 100) << "the scene must have a contact";
  EXPECT_GT(r.labels.correct, 0.95 * r.labels.known);
  EXPECT_LE(r.paper.invalid, 0.2 * r.naive.invalid);
  EXPECT_GE(r.paper.valid, 0.95 * r.naive.valid);
  ExpectContactBandHelps(r);
}

// A 3-frame chain (sec. 3: "2-3 frames on average") over 9 degrees: the stale
// posture leaves more wrong labels where the forearm now covers the pelvis,
// but the refined graph still drops most invalid edges and keeps the valid ones.
TEST(MvsContact, ThreeFlowFramesStillDropMostInvalidEdges) {
  const ContactResult r = RunContact(3, 3, FlowOptions{});
  ASSERT_GT(r.naive.invalid, 100);
  EXPECT_GT(r.labels.correct, 0.9 * r.labels.known);
  EXPECT_LE(r.paper.invalid, 0.5 * r.naive.invalid);
  EXPECT_GE(r.paper.valid, 0.95 * r.naive.valid);
  ExpectContactBandHelps(r);
}

}  // namespace
}  // namespace mkpose
