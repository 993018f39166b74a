// The Minimum Background model (paper sec. 2, ref. [12]: Greff et al., "A
// comparison between background subtraction algorithms using a consumer depth
// camera", VISAPP 2012), one per Kinect depth image.
//
// What is taken from where:
// - [12]: per pixel the background is the farthest depth seen (a depth camera
//   sees the background behind every moving object at some time); foreground is
//   what is nearer than it. The model only ever moves farther.
// - Khoshelham & Elberink, "Accuracy and resolution of Kinect depth data",
//   Sensors 2012: the Kinect v1 random depth error grows with the square of the
//   depth, sigma_z = 1.425e-3 * z^2 (m); the margin is a multiple of it.
// - Ours: the first depth a pixel sees is its provisional background;
//   "farthest" means farthest *stable*: a farther depth replaces the
//   background only once it has been seen `stable_frames` times (not
//   necessarily in a row), so a single far outlier does not move it; the
//   background depth is the mean of the samples within the margin of it (a plain
//   maximum of noisy samples is biased far by a few sigma).
//
// The subject is in the scene from the first frame (the sequences start in a
// T-pose), so at pixels the subject never uncovers the "farthest depth seen" is
// the subject itself. Two things handle that:
// - The work cell (world bounds above the floor): a pixel is foreground only if
//   its current point lies inside it. A background point outside the cell or on
//   the floor is "structural": surely scene, never anything else.
// - Region growing: a pixel whose background point is inside the cell (it may
//   be the subject, or a table) and whose depth is at or beyond that
//   background (the subject may have moved away along the ray) is
//   foreground when it is joined, by depth-continuous 4-neighbours, to a
//   seed: a pixel clearly nearer than a background seen before (with at least
//   `seed_min_neighbours` such 4-neighbours, so that noise is no seed; a
//   pixel valid for the first time is never a seed). A component without a
//   seed (noise, a static table) stays background. Pixels at such a
//   background join freely only in a discovery window after the view's first
//   seeds (the still subject is found then); later only where they were
//   foreground the frame set before, or near the last frame set's moving
//   points (SetPreviousForeground): a still part stays found and seeds
//   itself, while a hand that comes near the table does not grow into it.
//   A still part stays found through an occlusion too: the "still
//   foreground" mark belongs to the background surface, so it is kept while a
//   nearer surface (a moving arm) hides the pixel or its depth is invalid (a
//   projector shadow), and the pixel seeds itself again when it reappears.
// - Scene evidence (ours; [12] and the paper are silent): a pixel at an
//   in-cell background that stays out of the foreground for `scene_frames`
//   frame sets from the view's first seeds on has a background of the scene
//   (a table top: the still subject is joined to its seeds, and so found, in
//   the first frame sets). Its background is then treated as structural:
//   never a candidate again while the depth stays within the margin of it (a
//   hand passing over the table is still foreground: it is nearer), until a
//   farther stable depth replaces that background. Without it, a hand or
//   forearm within the growth's depth step of the table top grew the table
//   into the foreground, and the grown patch then seeded itself for ever.
// - A pixel with no background yet (valid for the first time, e.g. out of a
//   limb's projector shadow) is a candidate beyond the background, never a
//   seed: it joins only a component grown from a seed (ours; [12] is silent).
// - Seeds from the other views (Extend, MultiViewForeground): a still limb
//   that one view sees cut off from the moving body is found where another
//   view sees it attached.
// What it cannot do: a subject that never moves at all has no seed and stays
// background; a subject touching a static object (a hand resting on the
// table) before that object's background is known to be scene may grow into
// it; a still part of the subject left out of the foreground for
// `scene_frames` is taken for scene and stays out while it stays where it is;
// an object brought into the scene stays foreground for ever (the model never
// moves nearer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mkpose/cloud/point_cloud.h"
#include "mkpose/io/sequence.h"
#include "mkpose/util/image.h"

namespace mkpose {

class OptionRegistry;

constexpr uint8_t kMaskForeground = 255;

struct BackgroundOptions {
  // [12] initialises the model from the first frames; no count is given. 30
  // frames (1 s at 30 Hz) see the sway of a subject standing in the T-pose.
  int init_frames = 30;
  // Times a farther depth must be seen before it becomes the background
  // (~0.17 s at 30 Hz): an outlier is seen once, a revealed surface every frame.
  int stable_frames = 5;
  // Kinect v1 noise model sigma_z = coeff * z^2 (Khoshelham & Elberink 2012).
  double noise_coeff = 1.425e-3;
  // Foreground is nearer than the background by more than
  // max(min_margin_m, margin_sigmas * sigma_z(background)).
  double margin_sigmas = 5.0;
  double min_margin_m = 0.03;
  // The work cell: foreground points lie inside it (see the header comment).
  WorkCell cell;
  // Region growing into pixels whose background lies inside the work cell.
  bool grow = true;
  // 4-neighbours joined when their depths differ by at most
  // max(grow_min_jump_m, grow_jump_sigmas * sigma_z): a body surface seen at a
  // grazing angle steps ~3 cm between 5 mm pixels at 3 m.
  double grow_jump_sigmas = 5.0;
  double grow_min_jump_m = 0.06;
  // A seed is a clearly-nearer pixel with at least this many clearly-nearer
  // 4-neighbours (0..4): lone noise pixels are no seeds, while the 1-2 pixel
  // band that a swaying subject uncovers is.
  int seed_min_neighbours = 2;
  // Pixels at an in-cell background (a still subject, or a table) are grown
  // into during this many frame sets after the view's first seeds (0.67 s at
  // 30 Hz: the still subject is discovered), later only where they were
  // foreground the frame set before: a hand that comes near the table does
  // not make the table foreground.
  int discovery_frames = 30;
  // Frame sets, counted from the view's first seeds, that a pixel at an
  // in-cell background must be seen out of the foreground before that
  // background is known to be scene (a table top) and is never grown into
  // again (0.5 s at 30 Hz: the still subject is joined to its seeds sooner;
  // 0 disables). Up to 255.
  int scene_frames = 15;
  // Settled pixels at their background four at a time (SSE2; the same answer
  // bit for bit); false: every pixel alone, the reference.
  bool vector_pass = true;
  void Register(OptionRegistry* r, const std::string& prefix);
  bool Check(std::string* why) const;
};

class MinimumBackground {
 public:
  // Throws OptionError when the options fail Check().
  MinimumBackground(const BackgroundOptions& options,
                    const KinectCalibration& calibration);

  // Adds one depth image (metres, 0 = invalid) to the model. Throws InputError
  // when its size is not the calibration's depth size.
  void Update(const ImageF& depth_m);
  // The foreground mask (kMaskForeground or 0) of a depth image against the
  // current model; invalid pixels are never foreground.
  void Foreground(const ImageF& depth_m, ImageU8* mask) const;
  // Foreground() against the model as it was, then Update(): one pass, the
  // per-frame call.
  void Apply(const ImageF& depth_m, ImageU8* mask);

  // Seeds from the other views (sec. 2 merges all Kinects' foreground): after
  // Apply() or Foreground() of this same depth image, adds to `mask` the
  // components grown from pixels that were candidates (in the cell, at or
  // beyond an in-cell background) and whose world point falls in an occupied
  // cell of `foreground` (the registered foreground of all views). A limb that
  // never moved and that this view sees cut off from the moving body (its
  // shoulder hidden behind the torso) is then still found. Returns the number
  // of pixels added.
  // The pixels added are appended to `added` (pixel order within each
  // component's growth) when it is not null.
  int Extend(const ImageF& depth_m, const OccupancyGrid& foreground, ImageU8* mask,
             std::vector<int32_t>* added = nullptr);

  // The foreground of all views in the previous frame set (nullptr: none):
  // pixels at an in-cell background join the growth where it was, after the
  // discovery window. Must outlive the next Apply()/Foreground().
  void SetPreviousForeground(const OccupancyGrid* previous) { previous_ = previous; }

  // True once init_frames images were added: masks before are not trusted.
  bool initialised() const { return frames_ >= options_.init_frames; }
  int frames() const { return frames_; }
  // The background depth (metres, 0 = none seen yet) of each pixel.
  ImageF BackgroundDepth() const;
  // Per pixel status of the last Foreground()/Apply() (for inspection): 1
  // clearly nearer than the background, 2 beyond an in-cell background (or
  // none seen yet), 3 at an in-cell background not known to be scene, 0 none
  // of those (at a structural or scene background) or outside the cell.
  const std::vector<uint8_t>& last_status() const { return status_; }
  // Pixels the last pass took four at a time (BackgroundOptions::vector_pass).
  int64_t last_vector_pixels() const { return vector_pixels_; }
  const BackgroundOptions& options() const { return options_; }
  const ViewProjector& projector() const { return projector_; }

 private:
  template <bool kClassify, bool kUpdate>
  void Pass(const ImageF& depth_m, ImageU8* mask) const;
  void CheckSize(const ImageF& depth_m) const;
  void Grow(const ImageF& depth_m, ImageU8* mask) const;
  // Breadth-first growth from queue_ over candidate pixels, in `mask`.
  int GrowFromQueue(const ImageF& depth_m, ImageU8* mask) const;

  BackgroundOptions options_;
  ViewProjector projector_;
  int width_ = 0, height_ = 0;
  int frames_ = 0;
  // Per pixel state: the background depth and its sample count in arrays of
  // their own (the pass reads them four pixels at a time), the rest one
  // struct per pixel.
  std::vector<float> bg_m_;    // background depth, 0 = none yet
  std::vector<uint8_t> bg_n_;  // samples averaged into bg_m_ (capped at 64)
  struct PixelState {
    float cand_m = 0;        // farther candidate depth, 0 = none
    uint8_t cand_n = 0;      // times the candidate was seen
    uint8_t structural = 0;  // 1: the background point lies outside the cell
    // Frame sets seen at this (in-cell) background and out of the foreground
    // since the first seeds; >= scene_frames: the background is scene.
    uint8_t scene_n = 0;
  };
  std::vector<PixelState> state_;
  // 1 where a depth at the background can be nothing but background (a
  // background, structural or scene): the pass then only refines the mean,
  // four pixels at a time. Derived from the state by Settle().
  std::vector<uint8_t> settled_;
  void Settle(int i) const;
  // scene_n from which a background is scene (beyond 255 when scene_frames is 0: never).
  int SceneLimit() const { return options_.scene_frames > 0 ? options_.scene_frames : 256; }
  void UpdatePixel(int i, float d, float margin, PixelState* s) const;
  std::vector<float> inv_count_;  // 1 / n for the running means
  // Scratch of one pass (mutable: Foreground() is const): 1 clearly nearer,
  // 2 at or beyond an in-cell background, 0 neither; the pixels with a
  // non-zero status, in pixel order.
  mutable std::vector<uint8_t> status_;
  mutable std::vector<int32_t> candidates_;
  mutable std::vector<int32_t> queue_;
  mutable int nearer_seeds_ = 0;       // clearly-nearer seeds of the last pass
  mutable int64_t vector_pixels_ = 0;  // pixels the last pass took four at a time
  // Per pixel flags of the last frame set (still_): foreground, and
  // foreground while at an in-cell background (kept while the pixel is hidden
  // by a nearer surface or invalid); those of the frame set
  // being made (next_still_, to which Extend() adds; it becomes still_ at the
  // next Apply()). A still part seeds itself; any former foreground may be
  // grown into.
  std::vector<uint8_t> still_, next_still_;
  // The pixels with a non-zero mark in next_still_ and in still_; the pixels
  // at an in-cell background in the last frame set (scene evidence).
  std::vector<int32_t> flagged_, last_flagged_, at_bg_;
  bool pending_ = false;
  const OccupancyGrid* previous_ = nullptr;
  int discovery_end_ = -1;  // frame at which the discovery window closes; -1 not opened
  const std::vector<uint8_t>& StillHistory() const;
};

}  // namespace mkpose
