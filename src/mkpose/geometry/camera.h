// Pinhole cameras with OpenCV's 5-parameter distortion (k1 k2 p1 p2 k3), in the
// OpenCV convention: x right, y down, z forward, pixel (u, v) centred at (u, v).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace mkpose {

// OpenCV's 5-parameter distortion (k1 k2 p1 p2 k3) of normalised coordinates
// (x, y) = (X/Z, Y/Z), in the precision the caller works in.
template <typename T>
inline void DistortNormalizedXY(const T dist[5], T x, T y, T* xd, T* yd) {
  const T k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const T r2 = x * x + y * y;
  const T radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  *xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  *yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
}

struct CameraModel {
  int width = 640;
  int height = 480;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  // k1 k2 p1 p2 k3, as cv::projectPoints takes them.
  Eigen::Matrix<double, 5, 1> dist = Eigen::Matrix<double, 5, 1>::Zero();

  // Camera point (metres) to distorted pixel. Points at z <= 0 give NaN.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_cam) const;
  // Normalised undistorted coordinates (x/z, y/z) to distorted pixel.
  Eigen::Vector2d DistortNormalized(const Eigen::Vector2d& xy) const;
  // Distorted pixel to normalised undistorted coordinates (x/z, y/z), by the
  // same fixed-point iteration as cv::undistortPoints (more iterations).
  Eigen::Vector2d UndistortPixel(const Eigen::Vector2d& uv) const;
  bool InImage(const Eigen::Vector2d& uv) const {
    return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < width - 0.5 && uv.y() < height - 0.5;
  }
};

// Per-pixel undistorted rays (x/z, y/z) of a camera, computed once: the depth
// back-projection of every frame is then one multiply per coordinate.
class UndistortTable {
 public:
  UndistortTable() = default;
  explicit UndistortTable(const CameraModel& camera);
  const Eigen::Vector2f& ray(int u, int v) const { return rays_[v * width_ + u]; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<Eigen::Vector2f> rays_;
};

}  // namespace mkpose
