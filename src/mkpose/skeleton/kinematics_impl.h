// Templated forward kinematics and capsule axis distance, for double and for
// ceres::Jet (automatic derivatives of eq. (1)). Internal to the skeleton module.
#pragma once

#include <ceres/rotation.h>

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "mkpose/skeleton/model.h"

namespace mkpose::internal {

template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using M3 = Eigen::Matrix<T, 3, 3>;

template <typename T>
struct PoseT {
  std::array<V3<T>, kNumJoints> joints;
  std::array<V3<T>, kNumSegments> a, b;  // capsule axes, index = segment - 1
  std::array<V3<T>, kNumModelLandmarks> landmarks;
};

template <typename T>
M3<T> FromAngleAxis(const T* aa) {
  M3<T> R;
  ceres::AngleAxisToRotationMatrix(aa, R.data());  // column-major, as Eigen
  return R;
}

template <typename T>
M3<T> Hinge(int axis, const T& angle) {
  using std::cos;
  using std::sin;
  const T c = cos(angle), s = sin(angle);
  const T zero(0), one(1);
  M3<T> R;
  if (axis == 0)
    R << one, zero, zero, zero, c, -s, zero, s, c;
  else if (axis == 1)
    R << c, zero, s, zero, one, zero, -s, zero, c;
  else
    R << c, -s, zero, s, c, zero, zero, zero, one;
  return R;
}

template <typename T>
V3<T> C(double x, double y, double z) {
  return V3<T>(T(x), T(y), T(z));
}

// `scale` (optional) multiplies lengths: [0] thigh and shank, [1] pelvis to
// torso and torso to neck, [2] upper arm and forearm (kNumLengthScales).
template <typename T>
void ForwardKinematicsT(const BodyDimensions& d, const T* q, PoseT<T>* out,
                        const T* scale = nullptr) {
  auto& J = out->joints;
  const auto& r = d.radius;
  const T leg = scale ? scale[0] : T(1), trunk = scale ? scale[1] : T(1);
  const T arm = scale ? scale[2] : T(1);
  auto Up = [](const T& len) { return V3<T>(T(0), T(0), len); };
  const V3<T> pelvis(q[0], q[1], q[2]);
  const M3<T> Rr = FromAngleAxis(q + kDofRootRx);
  const V3<T> torso = pelvis + Rr * Up(trunk * d.pelvis_to_torso);
  const M3<T> Rt = Rr * FromAngleAxis(q + kDofSpine);
  const V3<T> neck = torso + Rt * Up(trunk * d.torso_to_neck);
  const M3<T> Rh = Rt * FromAngleAxis(q + kDofNeck);
  const V3<T> head_dir = Rh * C<T>(0, 0, 1);
  const V3<T> head_top = neck + head_dir * T(d.neck_to_head_top);
  const V3<T> head = head_top - head_dir * T(r[kHead]);  // the capsule's axis end
  J[kJPelvis] = pelvis;
  J[kJTorso] = torso;
  J[kJNeck] = neck;
  J[kJHead] = head - head_dir * T(HeadAxisBeyondJoint(d));
  out->a[kHead - 1] = neck, out->b[kHead - 1] = head;
  out->a[kTorso - 1] = torso, out->b[kTorso - 1] = neck;
  out->a[kPelvis - 1] = pelvis + Rr * C<T>(0, d.hip_half_width, 0);
  out->b[kPelvis - 1] = pelvis + Rr * C<T>(0, -d.hip_half_width, 0);
  out->landmarks[0] = head_top;
  out->landmarks[5] = neck;

  for (int side = 0; side < 2; ++side) {  // 0 left (+y), 1 right (-y)
    const double y = side == 0 ? 1 : -1;
    const int sh = side ? kJRShoulder : kJLShoulder, el = side ? kJRElbow : kJLElbow;
    const int wr = side ? kJRWrist : kJLWrist, hd = side ? kJRHand : kJLHand;
    const int dof = side ? kDofRShoulder : kDofLShoulder;
    const int ua = side ? kRUpperArm : kLUpperArm;
    J[sh] = neck + Rt * C<T>(0, y * d.shoulder_half_width, -d.shoulder_drop);
    const M3<T> Ru = Rt * FromAngleAxis(q + dof);
    J[el] = J[sh] + Ru * V3<T>(T(0), arm * (y * d.upper_arm), T(0));
    const M3<T> Rf = Ru * Hinge(2, q[dof + 3]);
    J[wr] = J[el] + Rf * V3<T>(T(0), arm * (y * d.forearm), T(0));
    const M3<T> Rw = Rf * Hinge(0, q[dof + 4]);
    const V3<T> hand_dir = Rw * C<T>(0, y, 0);
    const V3<T> tip = J[wr] + hand_dir * T(d.hand);
    J[hd] = (J[wr] + tip) * T(0.5);
    out->a[ua - 1] = J[sh], out->b[ua - 1] = J[el];
    out->a[ua] = J[el], out->b[ua] = J[wr];
    out->a[ua + 1] = J[wr], out->b[ua + 1] = tip - hand_dir * T(r[ua + 2]);
    out->landmarks[1 + side] = tip;
    out->landmarks[6 + 2 * side] = J[wr];
    out->landmarks[7 + 2 * side] = J[el];

    const int hip = side ? kJRHip : kJLHip, kn = side ? kJRKnee : kJLKnee;
    const int an = side ? kJRAnkle : kJLAnkle, ft = side ? kJRFoot : kJLFoot;
    const int hdof = side ? kDofRHip : kDofLHip;
    const int th = side ? kRThigh : kLThigh;
    J[hip] = pelvis + Rr * C<T>(0, y * d.hip_half_width, -d.hip_drop);
    const M3<T> Rth = Rr * FromAngleAxis(q + hdof);
    J[kn] = J[hip] + Rth * Up(leg * -d.thigh);
    const M3<T> Rs = Rth * Hinge(1, q[hdof + 3]);
    J[an] = J[kn] + Rs * Up(leg * -d.shank);
    const M3<T> Rft = Rs * Hinge(1, q[hdof + 4]);
    const V3<T> foot = Rft * C<T>(d.foot_forward, 0, -d.foot_drop);
    const double foot_len = std::hypot(d.foot_forward, d.foot_drop);
    const V3<T> ftip = J[an] + foot;
    J[ft] = J[an] + foot * T(2.0 / 3.0);
    out->a[th - 1] = J[hip], out->b[th - 1] = J[kn];
    out->a[th] = J[kn], out->b[th] = J[an];
    out->a[th + 1] = J[an], out->b[th + 1] = ftip - foot * T(r[th + 2] / foot_len);
    out->landmarks[3 + side] = ftip;
    out->landmarks[10 + 2 * side] = J[an];
    out->landmarks[11 + 2 * side] = J[kn];
  }
}

// The point of the segment [a, b] nearest p, for any scalar.
template <typename T>
V3<T> NearestOnSegmentT(const V3<T>& p, const V3<T>& a, const V3<T>& b) {
  const V3<T> ab = b - a;
  const T len2 = ab.squaredNorm();
  T t = len2 > T(1e-24) ? (p - a).dot(ab) / len2 : T(0);
  if (t < T(0)) t = T(0);
  if (t > T(1)) t = T(1);
  return a + ab * t;
}

// Distance from p to the segment [a, b], as geometry/distance.cc, for any
// scalar; the epsilon keeps the derivative finite on the axis.
template <typename T>
T PointSegmentDistanceT(const V3<T>& p, const V3<T>& a, const V3<T>& b) {
  using std::sqrt;
  return sqrt((p - NearestOnSegmentT(p, a, b)).squaredNorm() + T(1e-12));
}

// The unit lateral of a flat segment [a, b] (FitOptions::trunk_half_flat_m):
// `across` (the shoulders' or the hips' line) made normal to the axis, for
// any scalar.
template <typename T>
V3<T> FlatLateralT(const V3<T>& across, const V3<T>& a, const V3<T>& b) {
  using std::sqrt;
  const V3<T> ax = b - a;
  const V3<T> n = across - ax * (across.dot(ax) / (ax.squaredNorm() + T(1e-12)));
  return n / sqrt(n.squaredNorm() + T(1e-12));
}

// Where across a flat segment's axis the point of its rectangle nearest p
// lies (FitOptions::trunk_half_flat_m): p's offset from a along the unit
// `lateral`, clamped to +-half_width, for any scalar.
template <typename T>
T FlatAcrossT(const V3<T>& p, const V3<T>& a, const V3<T>& lateral, double half_width) {
  T s = (p - a).dot(lateral);
  if (s < T(-half_width)) s = T(-half_width);
  if (s > T(half_width)) s = T(half_width);
  return s;
}

// Distance between the segments [p0, p1] and [q0, q1] (Ericson, Real-Time
// Collision Detection, sec. 5.1.9), as geometry/distance.cc, for any scalar.
// A tiny epsilon under the root keeps the derivative finite at contact.
template <typename T>
T SegmentDistanceT(const V3<T>& p0, const V3<T>& p1, const V3<T>& q0, const V3<T>& q1) {
  using std::sqrt;
  const V3<T> d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const T a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const T c = d1.dot(r), b = d1.dot(d2);
  const T denom = a * e - b * b;
  auto clamp01 = [](const T& x) { return x < T(0) ? T(0) : (x > T(1) ? T(1) : x); };
  T s = denom > T(1e-12) ? clamp01((b * f - c * e) / denom) : T(0);
  T t = (b * s + f) / e;
  if (t < T(0)) {
    t = T(0);
    s = clamp01(-c / a);
  } else if (t > T(1)) {
    t = T(1);
    s = clamp01((b - c) / a);
  }
  const V3<T> diff = (p0 + d1 * s) - (q0 + d2 * t);
  return sqrt(diff.squaredNorm() + T(1e-12));
}

}  // namespace mkpose::internal
