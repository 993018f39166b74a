// The front end's point cloud: world points that remember where they came from
// (Kinect and depth pixel), so that later stages can look up colour, truth
// labels or the depth image of any point. Also the work cell and the per-view
// world rays shared by the background and registration stages.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mkpose/io/sequence.h"

namespace mkpose {

class OptionRegistry;

struct Cloud {
  std::vector<Eigen::Vector3f> xyz;  // world frame, metres
  std::vector<uint8_t> view;         // Kinect index
  std::vector<int32_t> pixel;  // v * width + u in its Kinect's depth image, -1 unknown

  size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  void clear();
  void reserve(size_t n);
  void push_back(const Eigen::Vector3f& p, uint8_t v, int32_t px) {
    xyz.push_back(p);
    view.push_back(v);
    pixel.push_back(px);
  }
  void Append(const Cloud& other);
  // The points at `indices`, in that order.
  Cloud Subset(const std::vector<int>& indices) const;
};

// The world work cell (FORMAT.md: x, y in [-2.5, 2.5], z in [0, 2]); z starts a
// little above the floor so that floor noise is not foreground, and ends a
// little above 2 m so that a tall subject's head is kept.
struct WorkCell {
  double min_x = -2.5;  // metres, world frame
  double max_x = 2.5;
  double min_y = -2.5;
  double max_y = 2.5;
  double min_z = 0.05;  // above the floor (z = 0): Kinect noise at 3-4 m is ~1-2 cm
  double max_z = 2.2;
  bool Contains(const Eigen::Vector3f& p) const {
    return p.x() >= min_x && p.x() <= max_x && p.y() >= min_y && p.y() <= max_y &&
           p.z() >= min_z && p.z() <= max_z;
  }
  void Register(OptionRegistry* r, const std::string& prefix);
  bool Check(std::string* why) const;
};

// World rays of every pixel of one Kinect's depth image, computed once:
// p_world = origin + depth_m * ray(u, v), where ray = world_from_ir_R * (x, y, 1)
// with (x, y) the undistorted normalised coordinates (FORMAT.md: undistort with
// ir_K/ir_dist, then rgb_from_ir, then the inverse of rgb_from_world). Same
// result as io's DepthProjector (a test checks it), one multiply-add per coordinate.
class ViewProjector {
 public:
  ViewProjector() = default;
  explicit ViewProjector(const KinectCalibration& calibration);
  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Vector3f& origin() const { return origin_; }
  const Eigen::Vector3f& ray(int pixel) const { return rays_[pixel]; }
  Eigen::Vector3f WorldPoint(int pixel, float depth_m) const {
    return origin_ + depth_m * rays_[pixel];
  }

 private:
  int width_ = 0, height_ = 0;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  std::vector<Eigen::Vector3f> rays_;
};

// Which cubic cells of a world grid over the work cell hold at least one
// point: a dense bitset (~260 KB at 3 cm over 5 x 5 x 2.2 m, it stays in cache),
// rebuilt per frame set. Points outside the bounds are not recorded and never
// occupied. Used to seed one view's foreground from the points of all views
// (see MinimumBackground::Extend).
class OccupancyGrid {
 public:
  explicit OccupancyGrid(double cell_m = 0.03, const WorkCell& bounds = WorkCell());
  void Build(const std::vector<Eigen::Vector3f>& points);
  bool Occupied(const Eigen::Vector3f& p) const {
    const int64_t c = Cell(p);
    return c >= 0 && (bits_[c >> 6] >> (c & 63) & 1u);
  }
  double cell_m() const { return cell_m_; }

 private:
  int64_t Cell(const Eigen::Vector3f& p) const {
    const float x = (p.x() - lo_.x()) * inv_, y = (p.y() - lo_.y()) * inv_,
                z = (p.z() - lo_.z()) * inv_;
    // Negated comparisons so that NaN is outside too.
    if (!(x >= 0.f && y >= 0.f && z >= 0.f && x < nx_ && y < ny_ && z < nz_)) return -1;
    return (static_cast<int64_t>(z) * ny_ + static_cast<int64_t>(y)) * nx_ +
           static_cast<int64_t>(x);
  }
  double cell_m_;
  float inv_;
  Eigen::Vector3f lo_;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<uint64_t> bits_;
};

}  // namespace mkpose
