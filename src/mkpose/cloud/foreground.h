// Foreground registration (paper sec. 2): "we segment and register the
// foreground by projecting the foreground pixel from each Kinect into the
// common world reference frame". Each point keeps its Kinect and pixel.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mkpose/cloud/background.h"
#include "mkpose/cloud/point_cloud.h"
#include "mkpose/io/sequence.h"
#include "mkpose/util/image.h"

namespace mkpose {

class OptionRegistry;

// Appends the world points of the pixels with a non-zero mask and a valid depth
// (metres, > 0) of one Kinect to `cloud`, in pixel order, tagged with `view`.
// Throws InputError when the image sizes differ from the projector's.
void AppendForeground(const ImageF& depth_m, const ImageU8& mask,
                      const ViewProjector& projector, int view, Cloud* cloud);

// The merged cloud of all views, views in order (the order is part of the
// result: downsampling keeps it deterministic).
Cloud RegisterForeground(const std::vector<const ImageF*>& depths,
                         const std::vector<const ImageU8*>& masks,
                         const std::vector<const ViewProjector*>& projectors);

struct ForegroundOptions {
  BackgroundOptions background;
  // Seed each view from the others' foreground (MinimumBackground::Extend):
  // a still limb that one view sees cut off from the moving body is found
  // where another view sees it attached.
  bool cross_view = true;
  // Cell of the occupancy grid of that test, m: about the voxel leaf.
  double cross_view_cell_m = 0.03;
  // After the discovery window (BackgroundOptions::discovery_frames), pixels
  // at an in-cell background join the foreground only where they were
  // foreground, or within a cell of this size of the last frame set's moving
  // points (a turning body shows new surface next to where it moved): 1.5
  // voxel leaves; larger lets a table that a hand comes near be grown into.
  double previous_cell_m = 0.045;
  void Register(OptionRegistry* r, const std::string& prefix);
  bool Check(std::string* why) const;
};

// The per-frame-set foreground stage of all Kinects: one MinimumBackground per
// view (its state carries from one frame set to the next), the masks, and the
// merged world cloud: views in order, pixels in order within a view, then the
// pixels that the cross-view seeds added, view by view.
class MultiViewForeground {
 public:
  // Throws OptionError when the options fail Check().
  MultiViewForeground(const ForegroundOptions& options,
                      const std::vector<KinectCalibration>& calibrations);
  // depths[k]: view k's depth (metres, 0 invalid), nullptr when the frame set
  // has no depth for that Kinect (its model is then not updated and it adds no
  // points). Throws InputError on sizes that differ from the calibration.
  void Process(const std::vector<const ImageF*>& depths, Cloud* cloud);
  // The masks of the last Process() (empty image for a view without depth).
  const std::vector<ImageU8>& masks() const { return masks_; }
  bool initialised() const;  // every view's model is initialised
  int num_views() const { return static_cast<int>(models_.size()); }
  const MinimumBackground& model(int k) const { return models_[k]; }
  const ViewProjector& projector(int k) const { return models_[k].projector(); }

 private:
  void ProcessViews(const std::vector<const ImageF*>& depths, Cloud* cloud);
  ForegroundOptions options_;
  std::vector<MinimumBackground> models_;
  std::vector<ImageU8> masks_;
  OccupancyGrid grid_, previous_;  // this frame set's first pass; the last final cloud
  bool has_previous_ = false;
  size_t last_points_ = 0;  // the last frame set's cloud size (a reserve hint)
  std::vector<int32_t> added_;
  std::vector<Eigen::Vector3f> moving_;
};

}  // namespace mkpose
