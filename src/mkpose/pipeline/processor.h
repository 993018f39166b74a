// The per-frame-set processor (Fig. 1). It owns no algorithm: it calls the
// stages in data-flow order and keeps the state that the feedback loop
// carries from one frame set to the next (background models, tracked blobs,
// each subject's posture tracker, the previous blob's labelled points, the
// optical flow chains).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mkpose/geometry/distance.h"
#include "mkpose/io/pcd.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/sequence.h"
#include "mkpose/pipeline/records.h"
#include "mkpose/skeleton/posture_tracker.h"
#include "mkpose/util/options.h"

namespace mkpose {

struct PipelineOptionsImpl;

// Every stage's options, by dotted name (OptionRegistry), with the paper's
// defaults. Copyable.
class PipelineOptions {
 public:
  PipelineOptions();
  PipelineOptions(const PipelineOptions& other);
  PipelineOptions& operator=(const PipelineOptions& other);
  ~PipelineOptions();
  // A registry bound to this object's fields, with every stage's Check().
  OptionRegistry& registry() { return *registry_; }
  const OptionRegistry& registry() const { return *registry_; }
  PipelineOptionsImpl& impl() { return *impl_; }
  const PipelineOptionsImpl& impl() const { return *impl_; }
  bool mvs_enabled() const;
  // mvs.label.previous_source is truth, truth_at_contacts or
  // truth_outside_contacts: the run needs truth label images
  // (mvs_previous_source() names the value for the error).
  bool mvs_needs_truth_labels() const;
  // mvs.label.previous_source is truth_skeleton: the run needs the truth
  // joints, given to FrameProcessor::SetTruthSkeleton after each frame set.
  bool mvs_needs_truth_skeleton() const;
  const std::string& mvs_previous_source() const;
  // Stage after which the pipeline stops ("all" = none): decode, background,
  // foreground, voxel, cluster, blobs, posture.
  std::string until = "all";
  int threads = 1;

 private:
  void Bind();
  std::unique_ptr<PipelineOptionsImpl> impl_;
  std::unique_ptr<OptionRegistry> registry_;
};

// One tracked human's outcome in a frame set.
struct SubjectOutput {
  int track = -1;
  std::string status;  // docs/RESULTS.md statuses
  bool has_posture = false;
  std::array<Eigen::Vector3d, kNumJoints> joints;  // world, metres
  std::vector<Capsule> capsules;
  int blob_points = 0;
  int fit_iterations = 0;
  double fit_cost = 0;
  // Graph and MVS statistics, -1 where not computed.
  int64_t naive_edges = -1, refined_edges = -1, rejected_a = -1, rejected_b = -1,
          rejected_c = -1, contact_removed = -1, invalid_naive = -1, invalid_refined = -1,
          valid_naive = -1, valid_refined = -1;
  // invalid_naive / invalid_refined split by the contact they cross (zero
  // without truth).
  ContactCounts invalid_naive_by_contact{}, invalid_refined_by_contact{};
  int64_t label_points = -1, unambiguous = -1, tie = -1, fallback_3d = -1, unlabelled = -1;
  // The vote's labels against the truth labels (not scored without truth),
  // and per truth segment.
  LabelTruth vote_truth;
  SegmentTruth vote_segments;
  // The previous blob's labels the vote started from (sec. 2.1's labelling by
  // the previous posture, or mvs.label.previous_source) against that blob's
  // truth; not scored without truth or previous posture. With vote_truth they
  // split the label errors between the labelling of the previous blob and the
  // vote.
  LabelTruth previous_truth;
  SegmentTruth previous_segments;
  // Where the vote's wrong votes came from: the previous blob's labels
  // (inherited) or a match across parts (spilled); scored as previous_truth.
  VoteTruth vote_sources;
  // The tracker's landmarks (eval's LandmarkRecord is made from these): each
  // primary's and secondary's state, the secondary rings' centroids (used or
  // gated), and each used primary's truth label (FORMAT.md's 16 * subject +
  // segment; -1 unused or no truth).
  LandmarkStates landmark_state = NotSoughtLandmarks();
  std::array<Eigen::Vector3f, kRecordSecondaries> secondary_position{};
  std::array<int, kRecordPrimaries> primary_truth_label{-1, -1, -1, -1, -1};
  // Per hand (0 left, 1 right), when its extremum is used: whether it pulled
  // the hand's axis instead of its tip (posture.hand_tip_min_fraction).
  std::array<bool, 2> hand_on_axis{};
  // Kept only when asked for (views/ dump): the blob, its labels and edges.
  std::vector<Eigen::Vector3f> points;
  std::vector<int> truth_labels, mvs_labels;
  // Each Kinect's vote per point (VoteResult::camera_votes, points.size()
  // times the cameras; empty: no vote).
  std::vector<int> camera_votes;
  std::vector<std::pair<int, int>> naive_edge_list, refined_edge_list;
  // The tracker's answer: AGEX extrema and the landmarks it assigned
  // (views/landmarks.csv).
  PostureEstimate estimate;
};

struct FrameOutput {
  int frame_set = 0;
  double host_time = 0;
  double time_spread_s = 0;
  int views = 0;
  int64_t foreground_points = 0;
  int64_t cloud_points = 0;
  int clusters = 0;
  int humans = 0;
  std::vector<SubjectOutput> subjects;
  std::array<double, kNumStages> stage_ms{};
  double total_ms = 0;
};

// A frame set after the per-view stages (decode, background, foreground,
// optical flow): what the rest of the pipeline needs of it. Made by
// FrameProcessor::Prepare, consumed by FrameProcessor::Finish.
struct PreparedFrame;
struct PreparedFrameDeleter {
  void operator()(PreparedFrame* p) const;
};
using PreparedFramePtr = std::unique_ptr<PreparedFrame, PreparedFrameDeleter>;

class FrameProcessor {
 public:
  // `calibrations` one per Kinect (empty for foreground-only sequences).
  FrameProcessor(const SequenceInfo& info, std::vector<KinectCalibration> calibrations,
                 const PipelineOptions& options);
  ~FrameProcessor();
  // Raw sequences: the whole pipeline from decoding; Finish(Prepare(set)).
  FrameOutput Process(const FrameSet& set, bool keep_details = false);
  // The two halves, so that a caller can overlap frame set N+1's per-view
  // stages with frame set N's posture (the results are the same: each half
  // keeps its own state and runs its frame sets in order). Prepare must be
  // called in frame-set order from one thread, Finish likewise from one
  // (possibly another) thread. `threads` overrides the options' thread count
  // for the per-view stages (0: the options').
  PreparedFramePtr Prepare(FrameSet set, int threads = 0);
  // Optional, on Prepare's thread after Prepare: the stages that keep no state
  // across frame sets (voxel grid, clustering, blob features), which Finish
  // runs otherwise.
  // A preparing thread ahead of Finish calls it to take work off the other
  // thread; the results are the same either way.
  void PrepareAhead(PreparedFrame& prepared);
  // Consumes `prepared`'s working data; its frame set stays readable (SetOf).
  FrameOutput Finish(PreparedFrame& prepared, bool keep_details = false);
  // The frame set a prepared frame holds (its images, for views/).
  static const FrameSet& SetOf(const PreparedFrame& prepared);
  // mvs.label.previous_source = truth_skeleton: the truth joint centres of the
  // subject matched to `track` in the frame set Finish returned last. The
  // next frame set labels that track's previous blob with the shape model on
  // them (CapsulesFromJoints, with the fitted radii) instead of on the fitted
  // posture; a frame set that follows one without them is an OptionError.
  void SetTruthSkeleton(int track, const std::array<Eigen::Vector3d, kNumJoints>& joints);
  // Foreground-only sequences: from the voxel grid on, MVS not available.
  FrameOutput ProcessForeground(int index, double host_time, const ForegroundCloud& cloud,
                                bool keep_details = false);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mkpose
