#include "mkpose/cloud/foreground.h"

#include <cstring>

#include <string>

#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

void AppendForeground(const ImageF& depth_m, const ImageU8& mask,
                      const ViewProjector& projector, int view, Cloud* cloud) {
  const int w = projector.width(), h = projector.height();
  auto size = [](int a, int b) { return std::to_string(a) + "x" + std::to_string(b); };
  if (depth_m.width != w || depth_m.height != h || depth_m.channels != 1)
    throw InputError("depth image of view " + std::to_string(view),
                     "size " + size(depth_m.width, depth_m.height) +
                         ", calibration says " + size(w, h));
  if (mask.width != w || mask.height != h || mask.channels != 1)
    throw InputError(
        "foreground mask of view " + std::to_string(view),
        "size " + size(mask.width, mask.height) + ", calibration says " + size(w, h));
  if (view < 0 || view > 255)
    throw InputError("view " + std::to_string(view), "view index must be 0..255");
  const int n = w * h;
  const float* depth = depth_m.data.data();
  const uint8_t* m = mask.data.data();
  int i = 0;
  auto pixel = [&](int j) {
    if (!m[j] || !(depth[j] > 0.f)) return;
    cloud->push_back(projector.WorldPoint(j, depth[j]), static_cast<uint8_t>(view), j);
  };
  // The mask is mostly empty: eight pixels at a time past the empty runs.
  for (; i + 8 <= n; i += 8) {
    uint64_t eight;
    std::memcpy(&eight, m + i, 8);
    if (eight == 0) continue;
    for (int j = i; j < i + 8; ++j) pixel(j);
  }
  for (; i < n; ++i) pixel(i);
}

Cloud RegisterForeground(const std::vector<const ImageF*>& depths,
                         const std::vector<const ImageU8*>& masks,
                         const std::vector<const ViewProjector*>& projectors) {
  if (depths.size() != masks.size() || depths.size() != projectors.size())
    throw InputError("frame set", "depth images, masks and projectors differ in number");
  Cloud cloud;
  for (size_t k = 0; k < depths.size(); ++k)
    AppendForeground(*depths[k], *masks[k], *projectors[k], static_cast<int>(k), &cloud);
  return cloud;
}

void ForegroundOptions::Register(OptionRegistry* r, const std::string& prefix) {
  background.Register(r, prefix + ".background");
  r->Add(prefix + ".cross_view", &cross_view,
         "seed each view's foreground from the other views' points");
  r->Add(prefix + ".cross_view_cell_m", &cross_view_cell_m,
         "occupancy cell of the cross-view seeds, m");
  r->Add(prefix + ".previous_cell_m", &previous_cell_m,
         "cell around the last frame set's moving points where still pixels may join, m");
}

bool ForegroundOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GT(cross_view_cell_m, 0.0);
  MKPOSE_CHECK_OPTION_GT(previous_cell_m, 0.0);
  return background.Check(why);
}

MultiViewForeground::MultiViewForeground(
    const ForegroundOptions& options, const std::vector<KinectCalibration>& calibrations)
    : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw OptionError("foreground: " + why);
  grid_ = OccupancyGrid(options_.cross_view_cell_m, options_.background.cell);
  // Where the moving subject was: coarser cells, a body shows new surface a
  // few centimetres from where its moving parts were.
  previous_ = OccupancyGrid(options_.previous_cell_m, options_.background.cell);
  if (calibrations.size() > 256) throw OptionError("foreground: more than 256 Kinects");
  for (const KinectCalibration& c : calibrations)
    models_.emplace_back(options_.background, c);
  masks_.resize(models_.size());
}

bool MultiViewForeground::initialised() const {
  for (const MinimumBackground& m : models_)
    if (!m.initialised()) return false;
  return true;
}

void MultiViewForeground::ProcessViews(const std::vector<const ImageF*>& depths,
                                       Cloud* cloud) {
  if (depths.size() != models_.size())
    throw InputError("frame set", std::to_string(depths.size()) + " depth images for " +
                                      std::to_string(models_.size()) + " Kinects");
  cloud->clear();
  // About last frame set's size: no regrowth of the three arrays point by point.
  cloud->reserve(last_points_ + last_points_ / 4);
  const int n = num_views();
  for (int k = 0; k < n; ++k)
    models_[k].SetPreviousForeground(has_previous_ ? &previous_ : nullptr);
  for (int k = 0; k < n; ++k) {
    if (depths[k] == nullptr) {
      masks_[k] = ImageU8();
      continue;
    }
    models_[k].Apply(*depths[k], &masks_[k]);
    AppendForeground(*depths[k], masks_[k], models_[k].projector(), k, cloud);
  }
  if (!options_.cross_view || cloud->empty()) return;
  grid_.Build(cloud->xyz);
  // The pixels each view gains are appended after the first pass's points,
  // view by view: the order stays a function of the input alone.
  for (int k = 0; k < n; ++k) {
    if (depths[k] == nullptr) continue;
    added_.clear();
    models_[k].Extend(*depths[k], grid_, &masks_[k], &added_);
    const float* depth = depths[k]->data.data();
    const ViewProjector& projector = models_[k].projector();
    for (int32_t i : added_)
      if (depth[i] > 0.f)
        cloud->push_back(projector.WorldPoint(i, depth[i]), static_cast<uint8_t>(k), i);
  }
}

void MultiViewForeground::Process(const std::vector<const ImageF*>& depths,
                                  Cloud* cloud) {
  ProcessViews(depths, cloud);
  last_points_ = cloud->size();
  // Only the points with evidence of motion (nearer than, or beyond, their
  // background) mark where the subject was: points of still surfaces would
  // let the foreground creep along a table that a hand touched.
  moving_.clear();
  for (size_t i = 0; i < cloud->size(); ++i)
    if (models_[cloud->view[i]].last_status()[cloud->pixel[i]] != 3)
      moving_.push_back(cloud->xyz[i]);
  previous_.Build(moving_);
  has_previous_ = true;
}

}  // namespace mkpose
