#include "mkpose/cloud/point_cloud.h"

#include <cmath>

#include "mkpose/geometry/camera.h"
#include "mkpose/util/check.h"
#include "mkpose/util/options.h"

namespace mkpose {

void Cloud::clear() {
  xyz.clear();
  view.clear();
  pixel.clear();
}

void Cloud::reserve(size_t n) {
  xyz.reserve(n);
  view.reserve(n);
  pixel.reserve(n);
}

void Cloud::Append(const Cloud& other) {
  xyz.insert(xyz.end(), other.xyz.begin(), other.xyz.end());
  view.insert(view.end(), other.view.begin(), other.view.end());
  pixel.insert(pixel.end(), other.pixel.begin(), other.pixel.end());
}

Cloud Cloud::Subset(const std::vector<int>& indices) const {
  Cloud out;
  out.reserve(indices.size());
  for (int i : indices) out.push_back(xyz[i], view[i], pixel[i]);
  return out;
}

void WorkCell::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".min_x", &min_x, "work cell lower x bound, m (world)");
  r->Add(prefix + ".max_x", &max_x, "work cell upper x bound, m (world)");
  r->Add(prefix + ".min_y", &min_y, "work cell lower y bound, m (world)");
  r->Add(prefix + ".max_y", &max_y, "work cell upper y bound, m (world)");
  r->Add(prefix + ".min_z", &min_z,
         "work cell lower z bound, m: above the floor (z = 0)");
  r->Add(prefix + ".max_z", &max_z, "work cell upper z bound, m");
}

bool WorkCell::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION(max_x > min_x, max_x, "> min_x");
  MKPOSE_CHECK_OPTION(max_y > min_y, max_y, "> min_y");
  MKPOSE_CHECK_OPTION(max_z > min_z, max_z, "> min_z");
  return true;
}

ViewProjector::ViewProjector(const KinectCalibration& calibration)
    : width_(calibration.ir.width), height_(calibration.ir.height) {
  const Eigen::Isometry3d world_from_ir = calibration.world_from_ir();
  const Eigen::Matrix3f R = world_from_ir.linear().cast<float>();
  origin_ = world_from_ir.translation().cast<float>();
  const UndistortTable table(calibration.ir);
  rays_.resize(static_cast<size_t>(width_) * height_);
  for (int v = 0; v < height_; ++v)
    for (int u = 0; u < width_; ++u) {
      const Eigen::Vector2f& xy = table.ray(u, v);
      rays_[v * width_ + u] = R * Eigen::Vector3f(xy.x(), xy.y(), 1.f);
    }
}

OccupancyGrid::OccupancyGrid(double cell_m, const WorkCell& bounds)
    : cell_m_(cell_m), inv_(static_cast<float>(1.0 / cell_m)) {
  lo_ = Eigen::Vector3f(bounds.min_x, bounds.min_y, bounds.min_z);
  nx_ = static_cast<int>(std::ceil((bounds.max_x - bounds.min_x) / cell_m)) + 1;
  ny_ = static_cast<int>(std::ceil((bounds.max_y - bounds.min_y) / cell_m)) + 1;
  nz_ = static_cast<int>(std::ceil((bounds.max_z - bounds.min_z) / cell_m)) + 1;
  bits_.assign((static_cast<size_t>(nx_) * ny_ * nz_ + 63) / 64, 0);
}

void OccupancyGrid::Build(const std::vector<Eigen::Vector3f>& points) {
  std::fill(bits_.begin(), bits_.end(), 0);
  for (const Eigen::Vector3f& p : points) {
    const int64_t c = Cell(p);
    if (c >= 0) bits_[c >> 6] |= uint64_t{1} << (c & 63);
  }
}

}  // namespace mkpose
