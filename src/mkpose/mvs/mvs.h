// The multi-view voting scheme's options in one place (sec. 2.1, 2.2), as the
// pipeline registers them: mvs.enabled, mvs.search_radius_px, ..., mvs.flow.*,
// mvs.label.*, mvs.refine.*, mvs.hands.*.
//
// How the pipeline calls the stages (it owns the state between frame sets):
//   state: one FlowChain per Kinect (its RGB camera), kept for the whole run;
//          the previous blob points with their views, the previous posture (one
//          SubjectCapsules per tracked subject, subject = index in sequence.yml),
//          and the frame id they belong to.
//   per frame set `frame`:
//     1. PushAll(chains, frame, greys, threads)   grey (or RGB) image per Kinect
//     2. if a previous posture exists (else: naive graph, no statistics):
//        labels_prev = LabelPreviousPoints(prev_points, prev_posture, options.label)
//        voter.SetPrevious(cameras, prev_frame, frame, prev_points, labels_prev,
//                          prev_views, prev_posture)
//        result = voter.Vote(points, views)     all human blobs' points together
//                                               (split the labels back per blob)
//        SeparateHands(blob_points, hand_history, frame, options.hands, &labels),
//        then RecordHands(...) for the next frame set (one history per subject)
//     3. per blob: refined = RefineGraph(naive, blob_labels, options.refine, &stats)
//        (or BuildRefinedGraph), handed to the extrema instead of the naive graph
//     4. with truth labels: CountEdgeValidity(naive, truth), (refined, truth),
//        CompareLabels(result.labels, truth)
//     5. after the fit: prev_* = this frame set's; chain.DropBefore(the frame the
//        next vote starts from); a failed fit keeps the older prev_* (longer chain,
//        up to mvs.flow.max_chain_frames)
//   cameras: VoteCameraFromCalibration(kinect calibration) (camera_from_calibration.h)
//   with .flow = &chains[k] and optionally the depth images for the z-test.
// Labels are LabelOf(subject, segment) everywhere, so several subjects share
// one vote and rule a) cuts edges between subjects.
#pragma once

#include <string>

#include "mkpose/mvs/flow.h"
#include "mkpose/mvs/hands.h"
#include "mkpose/mvs/label.h"
#include "mkpose/mvs/refine.h"
#include "mkpose/mvs/vote.h"

namespace mkpose {

class OptionRegistry;

struct MvsOptions {
  // false: the naive baseline (no labelling, no flow, the naive graph throughout).
  bool enabled = true;
  LabelOptions label;
  FlowOptions flow;
  VoteOptions vote;  // registered directly under the prefix: mvs.search_radius_px ...
  RefineOptions refine;
  HandOptions hands;  // after the vote, before the refinement (mvs/hands.h)
  // prefix "mvs": mvs.enabled, mvs.<vote fields>, mvs.flow.*, mvs.label.*,
  // mvs.refine.*, mvs.hands.*
  void Register(OptionRegistry* registry, const std::string& prefix);
  bool Check(std::string* why) const;
};

}  // namespace mkpose
