// The cost functor of eq. (1), templated for ceres::Jet. Public only so that
// tests can check automatic against numeric derivatives.
#pragma once

#include <ceres/jet.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "mkpose/geodesic/landmarks.h"
#include "mkpose/geometry/body.h"
#include "mkpose/skeleton/fit.h"
#include "mkpose/skeleton/kinematics_impl.h"

namespace mkpose::internal {

inline double ScalarPart(double x) { return x; }
template <typename J>
double ScalarPart(const J& x) {
  return x.a;  // ceres::Jet
}
template <typename T>
Eigen::Vector3d ScalarPart(const V3<T>& v) {
  return {ScalarPart(v[0]), ScalarPart(v[1]), ScalarPart(v[2])};
}

// A one-derivative Jet carrying a Jet's scalar part: every ceres::Jet
// operation computes its scalar part from its operands' scalar parts alone,
// by one formula for all N (division as a * (1 / b), not a / b), and Eigen
// evaluates expressions of any Jet the same way (NumTraits<Jet> do not depend
// on N), so SegmentDistanceT over ScalarJet gives, bit for bit, the scalar
// part of SegmentDistanceT over the full Jet at a fraction of its cost.
template <typename J>
struct ScalarJetOf {
  using type = ceres::Jet<double, 1>;
  static V3<type> Of(const V3<J>& v) {
    return V3<type>(type(v[0].a), type(v[1].a), type(v[2].a));
  }
};
template <typename T>
constexpr bool kIsJet = !std::is_same_v<T, double>;

// v / |v|, kept finite at 0 (the epsilon).
template <typename T>
V3<T> UnitT(const V3<T>& v) {
  using std::sqrt;
  return v / sqrt(v.squaredNorm() + T(1e-24));
}

struct PostureCost {
  // `blob` (optional): the points FitOptions::surface_weight's term samples.
  PostureCost(const BodyDimensions& dims, const std::vector<std::pair<int, int>>& pairs,
              const LandmarkTargets& targets, const FitOptions& options,
              const PostureParams& start,
              const std::vector<Eigen::Vector3f>* blob = nullptr,
              const std::vector<int>* blob_labels = nullptr)
      : dims(dims),
        pairs(IntersectionTermPairs(pairs, options)),
        targets(targets),
        options(options),
        start(start) {
    for (int l = 0; l < kNumModelLandmarks; ++l)
      if (targets.valid[l]) active.push_back(l);
    // FitOptions::elbow_ring_along_share and bent_elbow_ring_weight, for the
    // elbows bent enough at the start.
    for (int arm = 0; arm < 2; ++arm) {
      const bool bent = std::abs(start[arm == 0 ? kDofLElbow : kDofRElbow]) >
                        options.elbow_ring_min_bend_rad;
      elbow_on_arm[arm] = bent && options.elbow_ring_along_share < 1;
      elbow_weight[arm] = bent ? options.bent_elbow_ring_weight : 1.0;
    }
    // FitOptions::toe_angle_deg's point, per foot: along the foot's axis and
    // toward its top from the toe sphere's centre (m).
    const double toe_angle = options.toe_angle_deg * M_PI / 180;
    for (int side = 0; side < 2; ++side) {
      const double r = dims.radius[side ? kRFoot : kLFoot];
      toe_along_m[side] = r * std::cos(toe_angle);
      toe_up_m[side] = r * std::sin(toe_angle);
    }
    if (blob != nullptr && blob_labels != nullptr && blob_labels->size() != blob->size())
      throw std::invalid_argument("FitPosture: " + std::to_string(blob_labels->size()) +
                                  " labels for " + std::to_string(blob->size()) +
                                  " blob points");
    if (options.surface_weight > 0 && blob != nullptr && !blob->empty()) {
      const size_t n = blob->size();
      const size_t m = std::min<size_t>(n, static_cast<size_t>(options.surface_samples));
      const bool labelled = blob_labels != nullptr && options.surface_labels;
      surface.reserve(m);
      for (size_t k = 0; k < m; ++k) {
        surface.push_back((*blob)[k * n / m].cast<double>());
        int c = -1;
        if (labelled) {
          const int l = (*blob_labels)[k * n / m];
          // The blob's own subject (0), segment l: capsule l - 1.
          if (SubjectOfLabel(l) == 0 && l >= 1 && l <= kNumSegments) c = l - 1;
        }
        surface_capsule.push_back(c);
      }
    }
    if (options.head_centroid_weight > 0 && blob != nullptr && blob_labels != nullptr) {
      // FitOptions::head_centroid_weight: the blob's own subject's (0) head.
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (size_t i = 0; i < blob->size(); ++i)
        if ((*blob_labels)[i] == LabelOf(0, kHead)) sum += (*blob)[i].cast<double>(), ++count;
      if (count >= options.head_centroid_min_points) {
        head_centroid = sum / count;
        has_head_centroid = true;
      }
    }
  }
  int num_residuals() const {
    return 3 * static_cast<int>(active.size()) + static_cast<int>(pairs.size()) +
           (options.temporal_weight > 0 ? kNumDof - kDofRootRx : 0) +
           (options.trunk_temporal_weight > 0 ? kDofSpine + 3 - kDofRootRx : 0) +
           (options.spine_straight_weight > 0 ? 3 : 0) +
           (options.wrist_straight_weight > 0 ? 2 : 0) + (has_head_centroid ? 3 : 0) +
           static_cast<int>(surface.size());
  }

  template <typename T>
  bool operator()(const T* q, T* residual) const {
    return Evaluate(q, static_cast<const T*>(nullptr), residual);
  }

  // With lengths scaled by `scale` (nullptr: 1); the caller adds the scales'
  // own prior.
  template <typename T>
  bool Evaluate(const T* q, const T* scale, T* residual) const {
    PoseT<T> pose;
    ForwardKinematicsT(dims, q, &pose, scale);
    int k = 0;
    for (int l : active) {
      const int arm = l == kNumPrimary + kLmLElbow   ? 0
                      : l == kNumPrimary + kLmRElbow ? 1
                                                     : -1;
      const double w = (l < 5 ? options.primary_weight : options.secondary_weight) *
                       (arm < 0 ? 1.0 : elbow_weight[arm]);
      T* r = residual + k;
      k += 3;
      if (arm >= 0 && elbow_on_arm[arm]) {
        // FitOptions::elbow_ring_along_share: from the nearest point of the
        // upper arm's or the forearm's axis (the nearer decided on scalar
        // parts), that share of the way to the elbow joint.
        const Eigen::Vector3d& p = targets.position[l];
        const V3<T> pt = p.cast<T>();
        V3<T> best = pt;
        double best_d = std::numeric_limits<double>::infinity();
        for (int seg :
             {arm == 0 ? kLUpperArm : kRUpperArm, arm == 0 ? kLForearm : kRForearm}) {
          const V3<T> c = NearestOnSegmentT(pt, pose.a[seg - 1], pose.b[seg - 1]);
          const double d = (ScalarPart(c) - p).norm();
          if (d < best_d) best_d = d, best = c;
        }
        const T share = T(options.elbow_ring_along_share);
        for (int c = 0; c < 3; ++c)
          r[c] = T(w) * (best[c] + share * (pose.landmarks[l][c] - best[c]) - T(p[c]));
      } else if ((l == kLmLHand || l == kLmRHand) && targets.hand_on_axis[l - kLmLHand]) {
        // LandmarkTargets::hand_on_axis: from the nearest point of the wrist
        // (landmark 6 or 8) to tip segment. The axis, not the surface: the
        // extremum is a surface point, so this pulls the hand up to its radius
        // toward it; with the radius subtracted arms_cross kept more invalid
        // edges (docs/EXPERIMENTS.md).
        const V3<T> pt = targets.position[l].cast<T>();
        const V3<T> c = NearestOnSegmentT(
            pt, pose.landmarks[kNumPrimary + (l == kLmLHand ? kLmLWrist : kLmRWrist)],
            pose.landmarks[l]);
        for (int e = 0; e < 3; ++e) r[e] = T(w) * (c[e] - pt[e]);
      } else if (l == kLmHead && options.head_on_sphere) {
        // FitOptions::head_on_sphere: from the nearest point of the head's
        // sphere (its centre the head capsule's axis end, radius the capsule's).
        const V3<T> pt = targets.position[l].cast<T>();
        using std::sqrt;
        // head_sphere_at_centre: about the Head joint, of radius its depth
        // below the head's top.
        const V3<T>& c =
            options.head_sphere_at_centre ? pose.joints[kJHead] : pose.b[kHead - 1];
        const T radius = T(options.head_sphere_at_centre ? dims.head_centre_below_top
                                                         : dims.radius[kHead]);
        const V3<T> d = pt - c;
        const T n = sqrt(d.squaredNorm() + T(1e-12));
        const T s = radius / n;
        for (int e = 0; e < 3; ++e) r[e] = T(w) * (c[e] + s * d[e] - pt[e]);
      } else if ((l == kLmLFoot || l == kLmRFoot) && options.toe_angle_deg > 0) {
        // FitOptions::toe_angle_deg: from the point of the foot's toe sphere
        // (its centre the foot capsule's axis end, radius the capsule's) that
        // angle from the foot's axis toward its top (at right angles to the
        // foot, on the shank's side).
        const int ft = l == kLmLFoot ? kLFoot : kRFoot;
        const V3<T>& ankle = pose.a[ft - 1];
        const V3<T>& centre = pose.b[ft - 1];
        const V3<T>& knee = pose.a[ft - 2];
        const V3<T> along = UnitT<T>(centre - ankle);
        V3<T> up = knee - ankle;
        up = UnitT<T>(up - up.dot(along) * along);
        const T ca(toe_along_m[l - kLmLFoot]), sa(toe_up_m[l - kLmLFoot]);
        for (int c = 0; c < 3; ++c)
          r[c] = T(w) * (centre[c] + ca * along[c] + sa * up[c] - T(targets.position[l][c]));
      } else {
        for (int c = 0; c < 3; ++c)
          r[c] = T(w) * (pose.landmarks[l][c] - T(targets.position[l][c]));
      }
      if (options.landmark_loss_m > 0 && w > 0) {  // w = 0: the residual is 0 anyway
        // Cauchy: |r'|^2 = c^2 log(1 + |r|^2 / c^2), r' along r (c in the
        // weighted units of r). log1p keeps f exact for small residuals (1 at
        // 0, where the epsilon keeps 0/0 away).
        using std::log1p;
        using std::sqrt;
        const double c2 = options.landmark_loss_m * options.landmark_loss_m * w * w;
        const T s2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + T(1e-30);
        const T f = sqrt(T(c2) * log1p(s2 / T(c2)) / s2);
        for (int c = 0; c < 3; ++c) r[c] *= f;
      }
    }
    // Eq. (1) sums c_ij over ordered pairs i != j: each unordered pair twice.
    const double wi = options.intersection_weight * std::sqrt(2.0);
    for (const auto& [i, j] : pairs) {
      // Most pairs are far apart: their residual is T(0), value and
      // derivatives, whatever the distance's derivatives are. Decide on the
      // distance's scalar part (the same value as the Jet's, see ScalarJetOf)
      // and differentiate only the pairs that may intersect.
      if constexpr (kIsJet<T>) {
        if (prune_separated_pairs) {
          using S = typename ScalarJetOf<T>::type;
          const S d0 = SegmentDistanceT(
              ScalarJetOf<T>::Of(pose.a[i - 1]), ScalarJetOf<T>::Of(pose.b[i - 1]),
              ScalarJetOf<T>::Of(pose.a[j - 1]), ScalarJetOf<T>::Of(pose.b[j - 1]));
          if (!(dims.radius[i] + dims.radius[j] - d0.a > 0)) {
            residual[k++] = T(0);
            continue;
          }
        }
      }
      const T d =
          SegmentDistanceT(pose.a[i - 1], pose.b[i - 1], pose.a[j - 1], pose.b[j - 1]);
      const T c = T(dims.radius[i] + dims.radius[j]) - d;
      residual[k++] = c > T(0) ? T(wi) * c : T(0);
    }
    if (options.temporal_weight > 0)
      for (int p = kDofRootRx; p < kNumDof; ++p)
        residual[k++] = T(options.temporal_weight) * (q[p] - T(start[p]));
    if (options.trunk_temporal_weight > 0)  // root rotation and spine
      for (int p = kDofRootRx; p < kDofSpine + 3; ++p)
        residual[k++] = T(options.trunk_temporal_weight) * (q[p] - T(start[p]));
    if (options.spine_straight_weight > 0)
      for (int p = kDofSpine; p < kDofSpine + 3; ++p)
        residual[k++] = T(options.spine_straight_weight) * q[p];
    if (options.wrist_straight_weight > 0)
      for (int side = 0; side < 2; ++side) {
        // FitOptions::wrist_straight_without_ring_only: 0 (the residual stays,
        // so that the count does not depend on the landmarks) where the ring is.
        const bool ring = targets.valid[kNumPrimary + (side ? kLmRWrist : kLmLWrist)];
        residual[k++] =
            options.wrist_straight_without_ring_only && ring
                ? T(0)
                : T(options.wrist_straight_weight) * q[side ? kDofRWrist : kDofLWrist];
      }
    if (has_head_centroid) {
      // FitOptions::head_centroid_weight: the Head joint's offset from the
      // centroid of the points labelled head, across the head's axis.
      const V3<T> axis = UnitT<T>(pose.b[kHead - 1] - pose.a[kHead - 1]);
      V3<T> d = pose.joints[kJHead] - head_centroid.cast<T>();
      d -= d.dot(axis) * axis;
      for (int c = 0; c < 3; ++c) residual[k++] = T(options.head_centroid_weight) * d[c];
    }
    if (!surface.empty()) {
      // Decided on the scalar parts: a sample inside any capsule costs 0;
      // outside, it pulls the capsule with the nearest axis (a thin limb on
      // the fat torso or pelvis keeps its own points) or, by
      // FitOptions::surface_rule, the nearest surface.
      const bool by_surface = options.surface_rule == "surface";
      std::array<Eigen::Vector3d, kNumSegments> a0, b0;
      for (int c = 0; c < kNumSegments; ++c) {
        a0[c] = ScalarPart(pose.a[c]);
        b0[c] = ScalarPart(pose.b[c]);
      }
      // FitOptions::trunk_half_flat_m: the torso's (capsule 1) and the
      // pelvis's (capsule 2) rectangles, spanned by the axis and the unit
      // lateral l (the shoulders' or the hips' line, made normal to the axis).
      const double hw = options.trunk_half_flat_m;
      std::array<V3<T>, 2> lat;
      std::array<Eigen::Vector3d, 2> lat0;
      if (hw > 0)
        for (int f = 0; f < 2; ++f) {
          const V3<T> across =
              f == 0 ? V3<T>(pose.joints[kJLShoulder] - pose.joints[kJRShoulder])
                     : V3<T>(pose.joints[kJLHip] - pose.joints[kJRHip]);
          lat[f] = FlatLateralT(across, pose.a[f + 1], pose.b[f + 1]);
          lat0[f] = ScalarPart(lat[f]);
        }
      auto flat = [&](int c) { return hw > 0 && (c == 1 || c == 2); };
      auto radius = [&](int c) {
        return flat(c) ? dims.flat_radius[c - 1] : dims.radius[c + 1];
      };
      // The distance to capsule c's axis (its rectangle when flat), with the
      // nearest point's place along the axis (*t) and across it (*s).
      auto axis_distance = [&](const Eigen::Vector3d& p, int c, double* t, double* s) {
        *s = 0;
        if (!flat(c)) return PointSegmentDistance(p, a0[c], b0[c], t);
        return FlatSegmentDistance(p, a0[c], b0[c], lat0[c - 1], hw, t, s);
      };
      const double w =
          options.surface_weight / std::sqrt(static_cast<double>(surface.size()));
      for (size_t si = 0; si < surface.size(); ++si) {
        const Eigen::Vector3d& p = surface[si];
        // The capsule the sample pulls, and whether it costs nothing.
        // t, s: where on the pulled capsule's axis (rectangle) the nearest
        // point is.
        int pulled = surface_capsule[si];
        bool inside = false;
        double t = 0, s = 0;
        if (pulled >= 0) {
          // FitOptions::surface_labels: its label's capsule, unless inside
          // that one, whatever other capsule contains it.
          inside = axis_distance(p, pulled, &t, &s) <= radius(pulled);
        } else {
          pulled = 0;
          double nearest_key = std::numeric_limits<double>::infinity();
          for (int c = 0; c < kNumSegments; ++c) {
            double tc = 0, sc = 0;
            const double axis = axis_distance(p, c, &tc, &sc);
            inside |= axis <= radius(c);
            const double key = by_surface ? axis - radius(c) : axis;
            if (key < nearest_key) nearest_key = key, pulled = c, t = tc, s = sc;
          }
        }
        // The pulled axis, shifted across to the nearest point when flat.
        V3<T> pa = pose.a[pulled], pb = pose.b[pulled];
        Eigen::Vector3d pa0 = a0[pulled], pb0 = b0[pulled];
        if (flat(pulled)) {
          const V3<T> shift = lat[pulled - 1] * T(s);
          pa += shift;
          pb += shift;
          pa0 += s * lat0[pulled - 1];
          pb0 += s * lat0[pulled - 1];
        }
        if (inside) {
          residual[k++] = T(0);
        } else if (kIsJet<T> && envelope_surface_derivatives) {
          // The distance to the axis with its derivatives by the envelope
          // theorem: at the nearest point c = a + t (b - a) the distance's
          // derivative along t is 0 (or t is clamped), so d|p - c| = -u . dc
          // with u = (p - c) / |p - c| and dc = (1 - t) da + t db. The same
          // value and derivatives as PointSegmentDistanceT's Jets (which
          // carry t's derivatives only to multiply them by ~0), at 6 N flops
          // instead of ~40 Jet operations
          // (Fit.EnvelopeSurfaceDerivativesMatchTheFullJets). A flat segment's
          // a and b are shifted by s l, s held for the same reason.
          const Eigen::Vector3d diff = p - (pa0 + (pb0 - pa0) * t);
          const double d = std::sqrt(diff.squaredNorm() + 1e-12);
          const Eigen::Vector3d u = diff / d;
          T r = T(w * (d - radius(pulled)));
          if constexpr (kIsJet<T>)
            r.v = -w * ((1 - t) * (u[0] * pa[0].v + u[1] * pa[1].v + u[2] * pa[2].v) +
                        t * (u[0] * pb[0].v + u[1] * pb[1].v + u[2] * pb[2].v));
          residual[k++] = r;
        } else {
          V3<T> fa = pose.a[pulled], fb = pose.b[pulled];
          if (flat(pulled)) {
            // s in full Jets too (the reference).
            const V3<T>& l = lat[pulled - 1];
            const T sj = FlatAcrossT(V3<T>(p.cast<T>()), fa, l, hw);
            fa += l * sj;
            fb += l * sj;
          }
          residual[k++] = T(w) * (PointSegmentDistanceT(V3<T>(p.cast<T>()), fa, fb) -
                                  T(radius(pulled)));
        }
      }
    }
    return true;
  }

  BodyDimensions dims;
  std::vector<std::pair<int, int>> pairs;
  LandmarkTargets targets;
  FitOptions options;
  PostureParams start;
  std::vector<int> active;
  std::array<bool, 2> elbow_on_arm{};    // left, right: the ring pulls the arm
  std::array<double, 2> elbow_weight{1, 1};  // left, right: bent_elbow_ring_weight or 1
  std::array<double, 2> toe_along_m{}, toe_up_m{};  // left, right: toe_angle_deg's point
  std::vector<Eigen::Vector3d> surface;  // the surface term's blob samples
  std::vector<int> surface_capsule;      // per sample: its label's capsule, or -1
  bool has_head_centroid = false;        // FitOptions::head_centroid_weight's term
  Eigen::Vector3d head_centroid = Eigen::Vector3d::Zero();
  // Off: every pair's distance in Jets (the reference the tests compare with).
  bool prune_separated_pairs = true;
  // Off: the surface samples' distances in full Jets (the reference).
  bool envelope_surface_derivatives = true;
};

// Eq. (1) with the length scales as a second parameter block and a prior
// pulling them to 1 (the T-pose initialisation's fit).
struct PostureAndLengthCost {
  PostureAndLengthCost(const PostureCost& cost, double prior_weight)
      : cost(cost), prior_weight(prior_weight) {}
  int num_residuals() const { return cost.num_residuals() + kNumLengthScales; }
  template <typename T>
  bool operator()(const T* q, const T* scale, T* residual) const {
    cost.Evaluate(q, scale, residual);
    const int n = cost.num_residuals();
    for (int k = 0; k < kNumLengthScales; ++k)
      residual[n + k] = T(prior_weight) * (scale[k] - T(1));
    return true;
  }
  PostureCost cost;
  double prior_weight;
};

}  // namespace mkpose::internal
