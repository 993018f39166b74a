#include "mkpose/geometry/camera.h"

#include <cmath>
#include <limits>

namespace mkpose {

Eigen::Vector2d CameraModel::DistortNormalized(const Eigen::Vector2d& xy) const {
  double xd, yd;
  DistortNormalizedXY(dist.data(), xy.x(), xy.y(), &xd, &yd);
  return {K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2)};
}

Eigen::Vector2d CameraModel::Project(const Eigen::Vector3d& p_cam) const {
  if (!(p_cam.z() > 0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  return DistortNormalized({p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z()});
}

Eigen::Vector2d CameraModel::UndistortPixel(const Eigen::Vector2d& uv) const {
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2), skew = K(0, 1);
  const double yd = (uv.y() - cy) / fy;
  const double xd = (uv.x() - cx - skew * yd) / fx;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  double x = xd, y = yd;
  for (int i = 0; i < 20; ++i) {
    const double r2 = x * x + y * y;
    const double icdist = 1.0 / (1 + r2 * (k1 + r2 * (k2 + r2 * k3)));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    const double nx = (xd - dx) * icdist, ny = (yd - dy) * icdist;
    // Converged (a few iterations for a Kinect's mild distortion): the rest
    // would change the result by less than this. Every run builds four tables
    // of 307,200 pixels, so this is start-up time of each `mkpose run`.
    const bool done = std::abs(nx - x) <= 1e-15 && std::abs(ny - y) <= 1e-15;
    x = nx;
    y = ny;
    if (done) break;
  }
  return {x, y};
}

UndistortTable::UndistortTable(const CameraModel& camera)
    : width_(camera.width), height_(camera.height), rays_(camera.width * camera.height) {
  for (int v = 0; v < height_; ++v)
    for (int u = 0; u < width_; ++u)
      rays_[v * width_ + u] = camera.UndistortPixel({u, v}).cast<float>();
}

}  // namespace mkpose
