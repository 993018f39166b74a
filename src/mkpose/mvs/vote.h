// The multi-view voting scheme (MVS, sec. 2.1): each Kinect RGB camera votes,
// per current blob point, for the segment of the nearest previous labelled
// point after moving it along the camera's optical flow chain.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "mkpose/geometry/camera.h"
#include "mkpose/mvs/flow.h"
#include "mkpose/mvs/label.h"
#include "mkpose/util/image.h"

namespace mkpose {

class OptionRegistry;

struct VoteOptions {
  // sec. 2.1: a camera votes when the nearest moved point lies within "a search
  // radius (15 pixels) plus an uncertainty based on the number of flow frames
  // used (2 times the number of frames)".
  double search_radius_px = 15;
  double px_per_flow_frame = 2;
  // sec. 2.1: with no vote, "the closest segment in 3D is chosen as long as it is
  // within a maximum distance" (no value given). 0.10 m: about one limb diameter
  // from the previous capsules' surface, which a limb covers in 2-3 flow frames
  // (~0.1 s each, sec. 3) at 0.3-0.5 m/s; beyond that a point is more likely
  // another object or a badly fitted part than that segment.
  double max_fallback_distance_m = 0.10;
  // Only cameras that see a point vote, and only visible previous points are
  // moved: a point is visible in its own view; in another view when the view's
  // depth image (if given) does not show a surface more than depth_tolerance_m
  // in front of it, or, with no depth image, when no point of the same blob
  // projects in front of it (a z-buffer of zbuffer_cell_px cells). Off: every
  // camera into whose image a point projects votes.
  bool visibility_test = true;
  int zbuffer_cell_px = 8;
  double zbuffer_tolerance_m = 0.06;
  double depth_tolerance_m = 0.06;
  // A camera votes only for moved previous points whose depth in that camera
  // (at the previous frame) is within this of the current point's: the flow
  // moves labels in 2D, and without it a hand held in front of the hip gives
  // its label to the hip points beside it in the image (sec. 2.1 is silent;
  // measured on synthetic hand_on_hip: thigh points labelled LHand at contact
  // onset). ~ a body part's travel in depth between frame sets plus Kinect
  // noise at 3 m: 0.05 (default); 0: off, the paper's image-only nearest point.
  // 0.05 alone did not lower the invalid edges kept, but with the previous
  // points' MVS labels (LabelOptions::previous_votes) it does: on synthetic
  // hand_on_hip seed 1, 63% -> 48% kept; across hand_on_hip and arms_cross,
  // seeds 1-3, 0.03 and 0.08 were each worse on some sequence and 0.05 the
  // only value with lower extremity errors than the naive graph on all six.
  double max_depth_difference_m = 0.05;
  // A camera's vote for a segment whose previous capsule is farther from the
  // point (surface distance) than the closest previous capsule by more than
  // this is dropped: labels moved in 2D spill across a contact onto the
  // touched part (synthetic hand_on_hip at onset: thigh points 5-10 cm from the
  // hand capsule but inside the thigh's labelled LHand, which made a spur the
  // hand extremum). ~ a limb's travel in one or two frame sets at 1 m/s:
  // 0.04 measured (sec. 2.1 is silent); 0 (default): off, every vote counts as
  // the paper has it (with 3 flow frames 0.04 drops valid votes).
  double max_vote_excess_m = 0.0;
  // Cell size of the per-camera grid of moved points (speed only: the answer
  // is the brute force's). Moved points lie ~1-2 px apart on a body at 2-3 m,
  // so the nearest is found in the first rings: 4 px took the vote stage from
  // 2.55 to 2.15 ms per frame set against 8 px (6 s tpose, 3 px: 2.05).
  int grid_cell_px = 4;
  // Not in the paper (sec. 2.1: the segment with most votes wins): when the
  // cameras vote for segments that are neither the same nor adjacent (the two
  // sides of a self-contact), leave the point unlabelled, so that rules b and
  // c attach it to its nearest labelled neighbours only. Off by default. On
  // synthetic hand_on_hip and arms_cross (3 s, seeds 1-3) it took the mean of
  // the invalid edges kept from 65.0% to 55.5%, valid kept >= 98.2%,
  // extremities still below the naive graph's (tests/e2e notes in issue 6).
  bool contested_unlabelled = false;
  void Register(OptionRegistry* registry, const std::string& prefix);
  bool Check(std::string* why) const;
};

// What the voter needs of one Kinect (the pipeline fills it from io's
// KinectCalibration: rgb, rgb_from_world, ir, ir_from_world = rgb_from_ir^-1 *
// rgb_from_world). The index of a camera in the cameras vector is its view index.
struct VoteCamera {
  CameraModel rgb;  // intrinsics + distortion; the image size bounds the votes
  Eigen::Isometry3d rgb_from_world = Eigen::Isometry3d::Identity();
  const FlowChain* flow = nullptr;  // this camera's chain; nullptr: no vote
  // Optional depth images (metres, 0 invalid) for the visibility z-test, in the
  // IR camera; nullptr: the z-buffer of the points themselves is used.
  CameraModel ir;
  Eigen::Isometry3d ir_from_world = Eigen::Isometry3d::Identity();
  const ImageF* depth_current = nullptr;
  const ImageF* depth_previous = nullptr;
};

enum class VoteOutcome : uint8_t {
  kUnambiguous = 0,
  kTie = 1,
  kFallback3d = 2,
  kUnlabelled = 3
};
// "unambiguous", "tie", "fallback_3d", "unlabelled" (labels.csv's words).
const char* ToString(VoteOutcome outcome);

struct CameraVoteStats {
  bool has_flow = false;    // the chain bridges previous_frame -> current_frame
  int flow_frames = 0;      // flow frames used (sec. 2.1's uncertainty term)
  double gate_px = 0;       // search_radius_px + px_per_flow_frame * flow_frames
  int previous_moved = 0;   // labelled previous points visible and moved inside the image
  int current_visible = 0;  // current points projecting into the image and visible
  int votes = 0;
};

// Per frame set (sec. 3's figures): each current point is exactly one of
// unambiguous, tie, fallback_3d, unlabelled.
struct VoteStats {
  int points = 0;
  int unambiguous = 0;  // one segment has the most votes
  int tie = 0;          // several segments share the most votes: closest in 3D
  int fallback_3d = 0;  // no vote: closest segment in 3D within the maximum distance
  int unlabelled = 0;   // no vote and no segment near enough: label 0
  int previous_points = 0;
  int previous_labelled = 0;
  std::vector<CameraVoteStats> cameras;
};

// A point's projection into a camera's RGB image.
struct ImageProjection {
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();
  float z = 0;            // depth in the camera, m
  bool in_image = false;  // false too behind the camera
};

// One camera's projections of a point set and the visibility test's answer.
struct CameraProjections {
  bool valid = false;       // computed (the camera had flow)
  bool depth_test = false;  // visibility from a depth image, else the z-buffer
  std::vector<ImageProjection> points;
  std::vector<uint8_t> visible;
};

struct VoteResult {
  std::vector<int> labels;  // LabelOf(subject, segment) per current point, 0 unlabelled
  std::vector<VoteOutcome> outcome;
  // 1 where the cameras' votes named segments that are neither the same nor
  // adjacent (a contact: the majority then decided, or the point stayed
  // unlabelled with VoteOptions::contested_unlabelled).
  std::vector<uint8_t> split;
  // camera_votes[i * cameras + k]: the label camera k voted for point i (0:
  // no vote), before the tally; `cameras` = stats.cameras.size().
  std::vector<int> camera_votes;
  // camera_sources[i * cameras + k]: the previous point (its index in
  // SetPrevious' points) whose label that vote is, -1 with no vote.
  std::vector<int> camera_sources;
  VoteStats stats;
  // Per camera: the current points' projections and visibility, which the
  // next frame set's SetPrevious() may reuse (these points are its previous).
  std::vector<CameraProjections> projections;
};

// The labels the vote was sure of: unambiguous and not split (0 elsewhere:
// ties, 3D fallbacks, unlabelled points, split votes). What the next frame
// set's labelling carries with mvs.label.carried_votes = confident.
std::vector<int> ConfidentLabels(const VoteResult& vote);

// Nearest of a set of image points within a radius, on a uniform grid. Ties in
// distance go to the lower index, so the answer is the brute force's.
class PixelGrid {
 public:
  PixelGrid() = default;
  PixelGrid(const std::vector<Eigen::Vector2f>& points, int width, int height,
            int cell_px);
  // Index of the nearest point with |p - q| <= radius, -1 when none; `dist_px`
  // (optional) gets its distance.
  int Nearest(const Eigen::Vector2f& q, float radius, float* dist_px = nullptr) const;
  // The same among the points j for which accept(j) holds.
  template <typename Accept>
  int NearestIf(const Eigen::Vector2f& q, float radius, const Accept& accept,
                float* dist_px = nullptr) const;

 private:
  bool empty_ = true;
  int nx_ = 0, ny_ = 0, cell_ = 1;
  std::vector<int> cell_start_, sorted_;
  std::vector<Eigen::Vector2f> sorted_points_;  // the points of sorted_, in its order
};

template <typename Accept>
int PixelGrid::NearestIf(const Eigen::Vector2f& q, float radius, const Accept& accept,
                         float* dist_px) const {
  if (empty_ || !(radius >= 0)) return -1;
  // Points outside the grid's span are clamped into border cells; a query far
  // outside is clamped too, and the ring bound below stays a lower bound because
  // it is measured from the clamped cell only when q lies inside it.
  const float fx = (q.x() + 0.5f) / cell_, fy = (q.y() + 0.5f) / cell_;
  const int cx = std::clamp(static_cast<int>(std::floor(fx)), 0, nx_ - 1);
  const int cy = std::clamp(static_cast<int>(std::floor(fy)), 0, ny_ - 1);
  const bool inside = fx >= 0 && fy >= 0 && fx < nx_ && fy < ny_;
  float best_d2 = radius * radius;
  int best = -1;
  const int max_ring =
      inside ? static_cast<int>(std::ceil(radius / cell_)) + 1 : std::max(nx_, ny_);
  for (int r = 0; r <= max_ring; ++r) {
    if (inside && r >= 1) {
      const float bound = static_cast<float>(r - 1) * cell_;
      if (bound * bound > best_d2) break;
    }
    const int x0 = cx - r, x1 = cx + r, y0 = cy - r, y1 = cy + r;
    const int xa = std::max(0, x0), xb = std::min(nx_ - 1, x1);
    if (xa > xb) continue;
    // Points stored in cell order: a run of cells of one row is one range.
    auto scan = [&](int y, int first_x, int last_x) {
      const int end = cell_start_[y * nx_ + last_x + 1];
      for (int k = cell_start_[y * nx_ + first_x]; k < end; ++k) {
        const float d2 = (sorted_points_[k] - q).squaredNorm();
        if (d2 > best_d2) continue;
        const int j = sorted_[k];
        if ((d2 < best_d2 || best < 0 || j < best) && accept(j)) {
          best_d2 = d2;
          best = j;
        }
      }
    };
    for (int y = std::max(0, y0); y <= std::min(ny_ - 1, y1); ++y) {
      if (y == y0 || y == y1) {
        scan(y, xa, xb);  // the ring's top and bottom rows
      } else {
        if (x0 >= 0) scan(y, x0, x0);  // its left and right columns
        if (x1 != x0 && x1 < nx_) scan(y, x1, x1);
      }
    }
  }
  if (best >= 0 && dist_px != nullptr) *dist_px = std::sqrt(best_d2);
  return best;
}

class MultiViewVoter {
 public:
  explicit MultiViewVoter(const VoteOptions& options);  // throws OptionError

  // The previous blob (frame `previous_frame`): its points, their labels (from
  // LabelPreviousPoints) and views (-1 or empty: unknown), and the previous
  // posture for the 3D tie-break and fallback. Labelled points are projected
  // into each camera and moved along its chain to `current_frame`; a camera
  // whose chain does not hold both frames has no flow and does not vote.
  // `reuse` (optional): VoteResult::projections of the Vote() that had these
  // same points and views as its current points, with these cameras, one frame
  // set earlier. A camera's entry is used when it is valid and its visibility
  // came from a depth image exactly when `depth_previous` is set now (the
  // caller passes as depth_previous the depth_current of that Vote()); the
  // answer is the same as without it.
  void SetPrevious(const std::vector<VoteCamera>& cameras, int64_t previous_frame,
                   int64_t current_frame, const std::vector<Eigen::Vector3f>& points,
                   const std::vector<int>& labels, const std::vector<int>& views,
                   const std::vector<SubjectCapsules>& posture,
                   const std::vector<CameraProjections>* reuse = nullptr);

  // Labels the current blob's points (views: the Kinect each came from, -1 or
  // empty: unknown). Call once per frame set with all blobs' points together
  // (the z-buffer then sees every occluder), or once per blob.
  VoteResult Vote(const std::vector<Eigen::Vector3f>& points,
                  const std::vector<int>& views) const;

 private:
  struct View {
    VoteCamera camera;
    CameraVoteStats stats;
    std::vector<int> labels;    // of the moved points, in grid order
    std::vector<float> depths;  // their depth in this camera at the previous frame
    std::vector<int> sources;   // their index among the previous points
    PixelGrid grid;
  };
  VoteOptions options_;
  std::vector<View> views_;
  std::vector<SubjectCapsules> posture_;
  int previous_points_ = 0, previous_labelled_ = 0;
};

// Visibility of points in one camera (VoteOptions' rule); exposed for tests.
// `depth` may be null; `own_views` may be empty.
std::vector<uint8_t> VisibleInCamera(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<int>& own_views, int camera_index,
                                     const VoteCamera& camera, const ImageF* depth,
                                     const VoteOptions& options);

}  // namespace mkpose
