// Closest-point distances between points and line segments (capsule axes):
// a capsule is the set of points within `radius` of its axis segment [a, b].
#pragma once

#include <Eigen/Core>

namespace mkpose {

// Distance from p to segment [a, b]; `t` (optional) gets the closest point's
// parameter in [0, 1].
double PointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, double* t = nullptr);

// Distance between segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision
// Detection, sec. 5.1.9); s and t (optional) get the closest points' parameters.
double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1,
                              double* s = nullptr, double* t = nullptr);

}  // namespace mkpose

namespace mkpose {

// One segment of the fitter's shape model (sec. 2): the points within `radius`
// of the axis [a, b]. `segment` is a Segment id (1..15).
struct Capsule {
  Capsule() = default;
  Capsule(const Eigen::Vector3d& a_, const Eigen::Vector3d& b_, double radius_, int segment_)
      : a(a_), b(b_), radius(radius_), segment(segment_) {}
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0;
  int segment = 0;
  // Signed distance from p to the capsule surface (negative inside).
  double SignedDistance(const Eigen::Vector3d& p) const {
    return PointSegmentDistance(p, a, b) - radius;
  }
};

}  // namespace mkpose
