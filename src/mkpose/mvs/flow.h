// Dense optical flow chains per Kinect RGB camera (sec. 2.1 and [18]): the
// flow images between consecutive grey frames from t_prev to t_next, along
// which the previous blob's labelled pixels are moved to the current frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mkpose/util/image.h"

namespace mkpose {

class OptionRegistry;
struct CameraModel;

// A rectangle of an image in full-resolution pixels: columns [x, x + width),
// rows [y, y + height). Empty when width or height is 0.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
};

struct FlowOptions {
  // "dis" (cv::DISOpticalFlow, fast on a CPU) or "farneback"
  // (cv::calcOpticalFlowFarneback, the dense CPU flow of the paper's era).
  std::string algorithm = "dis";
  // DIS preset: "ultrafast", "fast" or "medium" (OpenCV's presets).
  std::string dis_preset = "ultrafast";
  // DIS finest pyramid level (0 = full resolution); -1: the preset's (ultrafast
  // and fast stop at level 2, a quarter of the image size; medium at 1).
  int dis_finest_scale = -1;
  // DIS spatial propagation of good flow vectors (OpenCV's default: more accurate,
  // 0.14 vs 0.25 px mean error on the tests' 3-frame chain). OpenCV 4.6 gives
  // byte-identical flow with it whatever cv::setNumThreads says (flow_test.cc
  // checks both settings, as DESIGN.md wants determinism).
  bool dis_spatial_propagation = true;
  // Farneback pyramid levels, window size and iterations (OpenCV's sample values).
  int farneback_levels = 3;
  int farneback_winsize = 15;
  int farneback_iterations = 3;
  // Compute the flow on half-size images and scale it back: 3x faster, but thin
  // limbs get lost (bench/README.md: 91% of invalid contact edges kept instead of 26%).
  bool half_resolution = false;
  // DIS only (and not with half_resolution): hand DIS the image already
  // reduced to its finest pyramid level (halved finest_scale times with
  // INTER_AREA, as DIS builds its pyramid) and run it at finest scale 0. The
  // flow has the same resolution as DIS's own (it upsamples its finest level
  // bilinearly; the chain looks the flow up bilinearly), without DIS's work
  // and output at full resolution.
  bool dis_prescale = true;
  // Frames kept per chain; older ones are dropped (streaming memory). sec. 3:
  // the chain "typically consists of 2-3 frames".
  int max_chain_frames = 8;
  // Compute each flow only inside the region of interest the pipeline passes
  // with every frame (where the foreground projects into the camera), grown by
  // roi_margin_px: previous points come from the previous frame's foreground
  // and land in the current one, so the rest of the image is never looked up.
  // The paper computed whole images on a GPU; this is mkpose's speed decision
  // (bench/README.md, e2e: with dis_prescale the flow stage went 10 -> 2.8 ms).
  bool roi = true;
  int roi_margin_px = 24;
  void Register(OptionRegistry* registry, const std::string& prefix);
  bool Check(std::string* why) const;
};

// One camera's chain. The pipeline pushes the camera's grey image of every
// frame set; the flow from the previous pushed frame to the new one is computed
// at once. Move() carries a pixel of an earlier frame to the latest frame.
class FlowChain {
 public:
  explicit FlowChain(const FlowOptions& options);  // throws OptionError
  ~FlowChain();
  FlowChain(FlowChain&&) noexcept;
  FlowChain& operator=(FlowChain&&) noexcept;

  // `grey`: 1 channel, or 3 (RGB, converted). All frames of a chain have one
  // size (std::invalid_argument otherwise). Frame ids increase (e.g. the frame
  // set index); a non-increasing id restarts the chain.
  // `roi`: where pixels of interest lie in this frame (full-resolution
  // pixels); the flow from the previous frame is then computed only on the
  // union of both frames' regions grown by options.roi_margin_px (at least
  // 128x128 working pixels), and a pixel outside it leaves the flow (Move
  // returns -1). nullptr, or options.roi false: the whole image. An empty
  // rectangle: nothing of interest in this frame.
  void Push(int64_t frame_id, const ImageU8& grey, const PixelRect* roi = nullptr);
  // Forgets frames older than frame_id (keeps frame_id itself).
  void DropBefore(int64_t frame_id);
  void Clear();

  bool Has(int64_t frame_id) const;
  int64_t latest_frame() const;  // -1 when empty
  int num_frames() const;
  int width() const;
  int height() const;
  // Flow frames between frame_id and the latest frame; -1 when frame_id is not kept.
  int FlowFramesFrom(int64_t frame_id) const;

  // Moves pixel `uv` (distorted pixel coordinates, centre convention) of frame
  // `frame_id` to the latest frame, one flow image after another with bilinear
  // lookup. Returns the flow frames used, or -1 when the frame is not kept or
  // the pixel leaves the image on the way.
  int Move(int64_t frame_id, Eigen::Vector2f* uv) const;
  // The same for many pixels; `valid[i]` = 0 where Move would return -1.
  // Returns the flow frames used (-1: frame not kept).
  int MoveAll(int64_t frame_id, std::vector<Eigen::Vector2f>* uv,
              std::vector<uint8_t>* valid) const;

  // Flow image i of the chain (frame i -> i+1 of the kept frames) at full
  // resolution, 2 channels (du, dv) in pixels; for tests and plots.
  Image<float> FlowImage(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The bounding rectangle, in camera's distorted pixels, of `points` (world
// frame) seen by a camera at `camera_from_world`, every `stride`-th point
// only; clipped to the image. A point in front of the camera but outside a
// generous field of view (|x/z| or |y/z| beyond 1.2, where the distortion
// polynomial is no longer monotonic) extends the rectangle to that image edge.
// Points behind the camera are ignored. Empty when no point is seen.
PixelRect ProjectedBounds(const std::vector<Eigen::Vector3f>& points,
                          const CameraModel& camera,
                          const Eigen::Isometry3d& camera_from_world, int stride);

// Pushes one frame set into several chains, one std::thread per chain up to
// `num_threads` (1: in the caller's thread). Each chain's result is the same
// whatever num_threads: chains are independent.
// `rois`: empty (whole images), or one region per chain.
void PushAll(const std::vector<FlowChain*>& chains, int64_t frame_id,
             const std::vector<const ImageU8*>& greys, int num_threads,
             const std::vector<PixelRect>& rois = {});

}  // namespace mkpose
