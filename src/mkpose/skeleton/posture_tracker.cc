#include "mkpose/skeleton/posture_tracker.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"
#include "mkpose/util/timer.h"

namespace mkpose {

bool PostureTrackerOptions::Check(std::string* why) const {
  if (!agex.Check(why) || !landmarks.Check(why) || !proportions.Check(why) ||
      !fit.Check(why))
    return false;
  if (agex.num_extrema != kNumPrimary) {
    if (why)
      *why = "agex.num_extrema must be 5 for the posture tracker (one per extremity)";
    return false;
  }
  MKPOSE_CHECK_OPTION_GT(min_measure_factor, 0.0);
  MKPOSE_CHECK_OPTION_GE(max_measure_factor, min_measure_factor);
  MKPOSE_CHECK_OPTION_GE(min_primary_landmarks, 1);
  MKPOSE_CHECK_OPTION_LE(min_primary_landmarks, kNumPrimary);
  MKPOSE_CHECK_OPTION_GT(max_secondary_jump_m, 0.0);
  MKPOSE_CHECK_OPTION_GT(max_arm_secondary_jump_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(min_geodesic_ratio, 0.0);
  MKPOSE_CHECK_OPTION_GT(max_reach_factor, 0.0);
  MKPOSE_CHECK_OPTION_GT(max_root_jump_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(min_hand_separation_m, 0.0);
  MKPOSE_CHECK_OPTION_LE(min_geodesic_ratio, 1.0);
  MKPOSE_CHECK_OPTION_GE(lost_min_geodesic_ratio, 0.0);
  MKPOSE_CHECK_OPTION_LE(lost_min_geodesic_ratio, 1.0);
  MKPOSE_CHECK_OPTION_GE(hand_tip_min_fraction, 0.0);
  MKPOSE_CHECK_OPTION_LE(hand_tip_min_fraction, 1.0);
  MKPOSE_CHECK_OPTION(extremum_labels == "off" || extremum_labels == "veto" ||
                          extremum_labels == "mirror",
                      extremum_labels, "off, veto or mirror");
  return true;
}

void PostureTrackerOptions::Register(OptionRegistry* r, const std::string& p) {
  agex.Register(r, p + "agex.");
  landmarks.Register(r, p + "landmarks.");
  proportions.Register(r, p + "proportions.");
  fit.Register(r, p + "fit.");
  r->Add(p + "measure_arm_length", &measure_arm_length,
         "initialisation: scale the arms to the T-pose's shoulder-to-fingertip length");
  r->Add(p + "measure_radii", &measure_radii,
         "initialisation: capsule radii from the points nearest each axis");
  r->Add(p + "min_measure_factor", &min_measure_factor,
         "measured radii and arm scale at least this factor of the proportions");
  r->Add(p + "max_measure_factor", &max_measure_factor,
         "measured radii and arm scale at most this factor of the proportions");
  r->Add(p + "min_primary_landmarks", &min_primary_landmarks,
         "tracking: fewest assigned primary landmarks for a fit");
  r->Add(p + "max_secondary_jump_m", &max_secondary_jump_m,
         "tracking: farthest a secondary landmark (neck, ankles, knees) may be from its "
         "prediction, m");
  r->Add(p + "max_arm_secondary_jump_m", &max_arm_secondary_jump_m,
         "tracking: the same for the wrist and elbow rings, m");
  r->Add(p + "max_reach_factor", &max_reach_factor,
         "tracking: an extremity within this factor of its limb length (+ max_jump_m) of "
         "the limb root");
  r->Add(p + "min_hand_separation_m", &min_hand_separation_m,
         "tracking: hand extrema closer than this are one hand; the one nearer its "
         "prediction is assigned, m (0 = off)");
  r->Add(p + "hand_tip_min_fraction", &hand_tip_min_fraction,
         "tracking: a hand extremum less than this fraction of the way from the previous "
         "wrist to the hand tip pulls the nearest point of the hand's axis, not the tip "
         "(0 = off, the paper)");
  r->Add(p + "max_root_jump_m", &max_root_jump_m,
         "tracking: a fit moving the pelvis farther than this is failed, m");
  r->Add(p + "min_geodesic_ratio", &min_geodesic_ratio,
         "tracking: an extremum's geodesic distance from the centre, at least this "
         "fraction of its label's at the T-pose");
  r->Add(p + "extremum_labels", &extremum_labels,
         "tracking: off (nearness to the prediction only, the paper), veto (an extremum "
         "the MVS labelled takes only the landmark of that segment or of its child) or "
         "mirror (it takes any but the facing limb's)",
         {"off", "veto", "mirror"});
  r->Add(
      p + "lost_min_geodesic_ratio", &lost_min_geodesic_ratio,
      "tracking: an extremum found only by a lost label's farther search, at least "
      "this fraction of the label's T-pose geodesic distance from the centre (0: off)");
}

double HandFraction(const Eigen::Vector3d& wrist, const Eigen::Vector3d& tip,
                    const Eigen::Vector3d& point) {
  const Eigen::Vector3d axis = tip - wrist;
  const double n2 = axis.squaredNorm();
  return n2 > 0 ? (point - wrist).dot(axis) / n2 : 1.0;
}

const char* PostureStatusName(PostureStatus s) {
  switch (s) {
    case PostureStatus::kNotInitialised:
      return "not_initialised";
    case PostureStatus::kInitialised:
      return "initialised";
    case PostureStatus::kTracked:
      return "tracked";
    case PostureStatus::kFitFailed:
      return "fit_failed";
    case PostureStatus::kLostLandmarks:
      return "lost_landmarks";
    case PostureStatus::kNoPoints:
      return "no_points";
  }
  return "?";
}

PostureTracker::PostureTracker() : PostureTracker(PostureTrackerOptions()) {}

PostureTracker::PostureTracker(const PostureTrackerOptions& options) : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw OptionError("posture: " + why);
}

void PostureTracker::Reset() {
  initialised_ = false;
  dims_ = BodyDimensions();
  q_ = PostureParams{};
  pairs_.clear();
  missing_.fill(0);
}

std::array<double, kNumSecondary> PostureTracker::SecondaryOffsets() const {
  const BodyDimensions& d = dims_;
  std::array<double, kNumSecondary> o;
  // From the head top the geodesic runs over the cranium, a quarter circle of
  // the head radius instead of the radius itself, then down to the neck.
  o[kLmNeck] = d.neck_to_head_top + (M_PI / 2 - 1) * d.radius[kHead];
  o[kLmLWrist] = o[kLmRWrist] = d.hand;
  o[kLmLElbow] = o[kLmRElbow] = d.hand + d.forearm;
  const double foot = std::hypot(d.foot_forward, d.foot_drop);
  o[kLmLAnkle] = o[kLmRAnkle] = foot;
  // From the toe tip the surface path reaches the shin over the instep, one
  // shank radius in front of the ankle joint, not through the joint.
  const double instep = std::hypot(d.foot_forward - d.radius[kLShank], d.foot_drop);
  o[kLmLKnee] = o[kLmRKnee] = instep + d.shank;
  return o;
}

namespace {
// Secondary landmark s is model landmark 5 + s; primary p is model landmark p.
LandmarkTargets Targets(const std::vector<Eigen::Vector3f>& points,
                        const std::array<int, kNumPrimary>& primary,
                        const SecondaryLandmarks& secondary) {
  LandmarkTargets t;
  for (int p = 0; p < kNumPrimary; ++p) {
    t.valid[p] = primary[p] >= 0;
    t.position[p] = t.valid[p] ? Eigen::Vector3d(points[primary[p]].cast<double>())
                               : Eigen::Vector3d::Zero();
  }
  for (int s = 0; s < kNumSecondary; ++s) {
    t.valid[kNumPrimary + s] = secondary.valid[s];
    t.position[kNumPrimary + s] = secondary.position[s].cast<double>();
  }
  return t;
}

void CopyLandmarks(const std::vector<Eigen::Vector3f>& points,
                   const std::array<int, kNumPrimary>& primary,
                   const SecondaryLandmarks& secondary, PostureEstimate* out) {
  out->primary_vertex = primary;
  for (int p = 0; p < kNumPrimary; ++p)
    out->primary_position[p] =
        primary[p] >= 0 ? points[primary[p]] : Eigen::Vector3f(Eigen::Vector3f::Zero());
  for (int s = 0; s < kNumSecondary; ++s) {
    out->secondary_vertex[s] = secondary.valid[s] ? secondary.vertex[s] : -1;
    out->secondary_position[s] = secondary.position[s];
  }
}
}  // namespace

void PostureTracker::FillPosture(PostureEstimate* out) const {
  const ModelPose pose = ForwardKinematics(dims_, q_);
  out->has_posture = true;
  out->joints = pose.joints;
  out->capsules = pose.capsules;
  out->q = q_;
}

PostureEstimate PostureTracker::Update(const std::vector<Eigen::Vector3f>& points,
                                       const Graph& graph,
                                       const std::vector<int>* labels) {
  PostureEstimate out;
  out.primary_vertex.fill(-1);
  out.secondary_vertex.fill(-1);
  for (auto& p : out.primary_position) p.setZero();
  for (auto& p : out.secondary_position) p.setZero();
  for (auto& j : out.joints) j.setZero();
  if (points.empty() || graph.num_vertices != static_cast<int>(points.size())) {
    out.status = PostureStatus::kNoPoints;
    out.message = points.empty() ? "empty blob" : "graph does not span the blob's points";
    if (initialised_) FillPosture(&out);
    return out;
  }
  Stopwatch watch;
  const AgexResult agex = FindAgex(points, graph, options_.agex);
  out.agex_ms = watch.ElapsedMs();
  out.extrema = agex.extrema;
  const Graph& g = agex.GraphUsed(graph);
  if (!initialised_) {
    if (!Initialise(points, g, agex, &out)) out.status = PostureStatus::kNotInitialised;
  } else {
    Track(points, g, agex, labels, &out);
  }
  return out;
}

bool PostureTracker::Initialise(const std::vector<Eigen::Vector3f>& points,
                                const Graph& graph, const AgexResult& agex,
                                PostureEstimate* out) {
  Stopwatch watch;
  TPoseLabelling tpose;
  std::string why;
  if (!LabelTPose(points, agex.extrema, options_.landmarks.tpose, &tpose, &why)) {
    out->message = "no T-pose: " + why;
    out->landmarks_ms = watch.ElapsedMs();
    return false;
  }
  const ProportionOptions& prop = options_.proportions;
  const double lo = options_.min_measure_factor, hi = options_.max_measure_factor;
  BodyDimensions dims = DimensionsFromHeight(tpose.height_m, prop);
  const Eigen::Vector3d fwd = tpose.forward.cast<double>();
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(fwd);
  const Eigen::Vector3d trunk = tpose.trunk_centre.cast<double>();
  const double pelvis_z =
      tpose.floor_z_m + dims.ankle_height + dims.shank + dims.thigh + dims.hip_drop;
  if (options_.measure_arm_length) {
    // Shoulder-to-fingertip, both sides, with the shoulders where the
    // proportions put them on the trunk axis: the arms' forward angle does not
    // shorten it as it would the hand-to-hand span.
    const double shoulder_z =
        pelvis_z + dims.pelvis_to_torso + dims.torso_to_neck - dims.shoulder_drop;
    double measured = 0;
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d shoulder = Eigen::Vector3d(trunk.x(), trunk.y(), shoulder_z) +
                                       (side ? -1 : 1) * dims.shoulder_half_width * left;
      measured += 0.5 * (points[tpose.vertex[side ? kLmRHand : kLmLHand]].cast<double>() -
                         shoulder)
                            .norm();
    }
    const double model = dims.upper_arm + dims.forearm + dims.hand;
    const double scale = std::clamp(measured / model, lo, hi);
    dims.upper_arm *= scale;
    dims.forearm *= scale;
    dims.hand *= scale;
  }
  dims_ = dims;
  const PostureParams rest =
      RestPosture({trunk.x(), trunk.y(), pelvis_z}, std::atan2(fwd.y(), fwd.x()));
  PostureParams q = rest;
  pairs_ = IntersectionPairs(dims_, q);
  SecondaryLandmarks secondary =
      ComputeSecondaryLandmarks(points, graph, tpose.vertex, SecondaryOffsets(),
                                agex.centre_distance_m, options_.landmarks);
  out->landmarks_ms = watch.ElapsedMs();

  watch.Restart();
  // The temporal term pulls toward the rest posture here: a T-pose is one, and
  // it keeps the trunk upright where no landmark holds it (sec. 2 gives the
  // trunk none between neck and knees).
  // The elbow rings pull the elbow joints here whatever
  // FitOptions::elbow_ring_along_share says: a straight arm's ring is where
  // its elbow is, and it is what splits the arm's length.
  FitOptions fit_options = options_.fit;
  fit_options.elbow_ring_along_share = 1;
  // Lengths measured at the T-pose (sec. 2): the scales of legs, trunk and
  // arms fitted with the posture. Small length errors matter: a vertical chain
  // 1 cm too long folds straight legs and shifts the pelvis by ~8 cm.
  LengthScales scales{1, 1, 1};
  FitSummary fit = FitPosture(dims_, pairs_, Targets(points, tpose.vertex, secondary),
                              fit_options, &q, &scales);
  if (fit.usable()) dims_ = ApplyLengthScales(dims_, scales);
  if (fit.usable() && options_.measure_radii) {
    // Radii: median distance of the points nearest each capsule axis.
    const ModelPose pose = ForwardKinematics(dims_, q);
    std::array<std::vector<double>, kNumSegments> dist;
    for (const auto& p : points) {
      double d = 0;
      const int best = NearestCapsuleAxis(pose, p.cast<double>(), &d);
      dist[best].push_back(d);
    }
    const BodyDimensions base = DimensionsFromHeight(tpose.height_m, prop);
    for (int s = 0; s < kNumSegments; ++s) {
      if (dist[s].size() < 3) continue;
      auto mid = dist[s].begin() + dist[s].size() / 2;
      std::nth_element(dist[s].begin(), mid, dist[s].end());
      const double r0 = base.radius[s + 1];
      dims_.radius[s + 1] = std::clamp(*mid, lo * r0, hi * r0);
    }
    if (fit_options.trunk_half_flat_m > 0)
      dims_.flat_radius =
          MeasureFlatTrunkRadii(dims_, pose, fit_options.trunk_half_flat_m, points);
    // Left and right alike: the mean of both sides.
    for (int s : {kLUpperArm, kLForearm, kLHand, kLThigh, kLShank, kLFoot}) {
      const int rs = s + (s < kLThigh ? 3 : 3);
      const double m = 0.5 * (dims_.radius[s] + dims_.radius[rs]);
      dims_.radius[s] = dims_.radius[rs] = m;
    }
    pairs_ = IntersectionPairs(dims_, q);
    secondary = ComputeSecondaryLandmarks(points, graph, tpose.vertex, SecondaryOffsets(),
                                          agex.centre_distance_m, options_.landmarks);
    fit = FitPosture(dims_, pairs_, Targets(points, tpose.vertex, secondary), fit_options,
                     &q);
    pairs_ = IntersectionPairs(dims_, q);
  }
  out->fit_ms = watch.ElapsedMs();
  out->fit = fit;
  CopyLandmarks(points, tpose.vertex, secondary, out);
  if (!fit.usable()) {
    out->message = "initial fit failed: " + fit.message;
    return false;
  }
  q_ = q;
  initialised_ = true;
  missing_.fill(0);
  for (int p = 0; p < kNumPrimary; ++p)
    tpose_centre_distance_[p] = agex.centre_distance_m[tpose.vertex[p]];
  out->status = PostureStatus::kInitialised;
  FillPosture(out);
  return true;
}

void PostureTracker::Track(const std::vector<Eigen::Vector3f>& points, const Graph& graph,
                           const AgexResult& agex, const std::vector<int>* labels,
                           PostureEstimate* out) {
  Stopwatch watch;
  const ModelPose predicted = ForwardKinematics(dims_, q_);
  std::array<Eigen::Vector3f, kNumPrimary> predicted_primary;
  for (int p = 0; p < kNumPrimary; ++p)
    predicted_primary[p] = predicted.landmarks[p].cast<float>();
  const LandmarkOptions& lo = options_.landmarks;
  std::array<double, kNumPrimary> caps;
  for (int p = 0; p < kNumPrimary; ++p)
    caps[p] = std::min(lo.max_search_m, lo.max_jump_m + missing_[p] * lo.jump_growth_m);
  // Extrema too near the centre to be an extremity (an elbow while the hand
  // touches the hip) are not candidates.
  std::vector<int> candidates;
  float shortest = std::numeric_limits<float>::infinity();
  for (float d : tpose_centre_distance_) shortest = std::min(shortest, d);
  for (int v : agex.extrema)
    if (agex.centre_distance_m[v] >= options_.min_geodesic_ratio * shortest)
      candidates.push_back(v);
  // Which label each candidate may take: the MVS labels' veto, then the lost
  // labels' farther search kept off extrema too near the centre (a ratio of
  // 0 masks nothing).
  std::vector<uint32_t> allowed(candidates.size(), (1u << kNumPrimary) - 1);
  if (options_.extremum_labels != "off" && labels != nullptr)
    allowed = ExtremumLabelMasks(graph, candidates, *labels,
                                 options_.extremum_labels == "veto"
                                     ? ExtremumVeto::kOwnSegment
                                     : ExtremumVeto::kMirroredLimb);
  for (size_t e = 0; e < candidates.size(); ++e)
    for (int p = 0; p < kNumPrimary; ++p) {
      const int v = candidates[e];
      if ((points[v] - predicted_primary[p]).norm() > lo.max_jump_m &&
          agex.centre_distance_m[v] <
              options_.lost_min_geodesic_ratio * tpose_centre_distance_[p])
        allowed[e] &= ~(1u << p);
    }
  std::array<int, kNumPrimary> primary =
      LabelByTracking(points, candidates, predicted_primary, caps, &allowed);
  DropCoincidentHands(points, predicted_primary, options_.min_hand_separation_m,
                      &primary);
  for (int p = 0; p < kNumPrimary; ++p)
    if (primary[p] >= 0 && agex.centre_distance_m[primary[p]] <
                               options_.min_geodesic_ratio * tpose_centre_distance_[p])
      primary[p] = -1;
  // Reach: an extremity stays within its limb's length of the limb's root in
  // the previous posture (a far-searching lost label must not grab a stray
  // extremum across the room).
  {
    const BodyDimensions& d = dims_;
    const auto& J = predicted.joints;
    const double arm = d.upper_arm + d.forearm + d.hand;
    const double leg = d.thigh + d.shank + std::hypot(d.foot_forward, d.foot_drop);
    const std::array<std::pair<int, double>, kNumPrimary> reach = {
        {{kJNeck, d.neck_to_head_top},
         {kJLShoulder, arm},
         {kJRShoulder, arm},
         {kJLHip, leg},
         {kJRHip, leg}}};
    for (int p = 0; p < kNumPrimary; ++p)
      if (primary[p] >= 0 &&
          (points[primary[p]].cast<double>() - J[reach[p].first]).norm() >
              options_.max_reach_factor * reach[p].second + options_.landmarks.max_jump_m)
        primary[p] = -1;
  }
  for (int p = 0; p < kNumPrimary; ++p)
    missing_[p] = primary[p] >= 0 ? 0 : missing_[p] + 1;
  // A hand extremum short of the previous posture's tip: a point of the hand
  // whose fingers lie on another part (hand_tip_min_fraction).
  if (options_.hand_tip_min_fraction > 0)
    for (int side = 0; side < 2; ++side) {
      const int p = kLmLHand + side;
      out->hand_on_axis[side] =
          primary[p] >= 0 &&
          HandFraction(predicted.landmarks[kNumPrimary + (side ? kLmRWrist : kLmLWrist)],
                       predicted.landmarks[p], points[primary[p]].cast<double>()) <
              options_.hand_tip_min_fraction;
    }
  const int assigned = static_cast<int>(
      std::count_if(primary.begin(), primary.end(), [](int v) { return v >= 0; }));
  SecondaryLandmarks secondary;
  secondary.vertex.fill(-1);
  for (auto& p : secondary.position) p.setZero();
  if (assigned >= options_.min_primary_landmarks) {
    secondary = ComputeSecondaryLandmarks(points, graph, primary, SecondaryOffsets(),
                                          agex.centre_distance_m, options_.landmarks);
    for (int s = 0; s < kNumSecondary; ++s) {
      const int limb = PrimaryOfSecondary(s);  // wrists and elbows: a hand's
      const bool arm = limb == kLmLHand || limb == kLmRHand;
      const double gate =
          arm ? options_.max_arm_secondary_jump_m : options_.max_secondary_jump_m;
      if (secondary.valid[s] &&
          (secondary.position[s].cast<double>() - predicted.landmarks[kNumPrimary + s])
                  .norm() > gate) {
        secondary.valid[s] = false;
        out->gated_vertex[s] = secondary.vertex[s];
      }
    }
  }
  out->landmarks_ms = watch.ElapsedMs();
  CopyLandmarks(points, primary, secondary, out);
  if (assigned < options_.min_primary_landmarks) {
    out->status = PostureStatus::kLostLandmarks;
    out->message = "only " + std::to_string(assigned) + " primary landmarks assigned";
    FillPosture(out);
    return;
  }
  watch.Restart();
  PostureParams q = q_;
  LandmarkTargets targets = Targets(points, primary, secondary);
  targets.hand_on_axis = out->hand_on_axis;
  out->fit =
      FitPosture(dims_, pairs_, targets, options_.fit, &q, nullptr, &points, labels);
  out->fit_ms = watch.ElapsedMs();
  const double root_jump =
      std::hypot(q[kDofRootTx] - q_[kDofRootTx], q[kDofRootTx + 1] - q_[kDofRootTx + 1],
                 q[kDofRootTx + 2] - q_[kDofRootTx + 2]);
  if (!out->fit.usable()) {
    out->status = PostureStatus::kFitFailed;
    out->message = out->fit.message;
  } else if (root_jump > options_.max_root_jump_m) {
    out->status = PostureStatus::kFitFailed;
    out->message = "the pelvis jumped " + std::to_string(root_jump) + " m";
  } else {
    q_ = q;
    out->status = PostureStatus::kTracked;
  }
  FillPosture(out);
}

}  // namespace mkpose
