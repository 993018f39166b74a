#include "mkpose/mvs/hands.h"

#include <stdexcept>

#include "mkpose/geometry/body.h"
#include "mkpose/util/check.h"
#include "mkpose/util/options.h"

namespace mkpose {

void HandOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".separate", &separate,
         "after the vote, give each hand point the hand whose constant-velocity "
         "predicted centroid is nearer (keeps crossing hands apart)");
  r->Add(prefix + ".min_points", &min_points,
         "points a hand's label needs for its centroid to be recorded");
  r->Add(prefix + ".max_gap_frames", &max_gap_frames,
         "frame sets between a hand's sightings, and since the last, beyond which it "
         "is not predicted");
}

bool HandOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(min_points, 1);
  MKPOSE_CHECK_OPTION_GE(max_gap_frames, 1);
  return true;
}

namespace {
int HandOfSegment(int segment) {
  return segment == kLHand ? 0 : segment == kRHand ? 1 : -1;
}
void CheckOneLabelPerPoint(const char* function, size_t labels, size_t points) {
  if (labels != points)
    throw std::invalid_argument(std::string(function) + ": " + std::to_string(labels) +
                                " labels for " + std::to_string(points) + " points");
}
}  // namespace

bool PredictHand(const HandHistory& history, int hand, int64_t frame,
                 const HandOptions& options, Eigen::Vector3d* centroid) {
  const HandHistory::Sighting& last = history.hands[hand][0];
  const HandHistory::Sighting& before = history.hands[hand][1];
  if (last.frame < 0 || before.frame < 0 || before.frame >= last.frame ||
      last.frame >= frame || last.frame - before.frame > options.max_gap_frames ||
      frame - last.frame > options.max_gap_frames)
    return false;
  const double ahead = static_cast<double>(frame - last.frame) /
                       static_cast<double>(last.frame - before.frame);
  *centroid = last.centroid + ahead * (last.centroid - before.centroid);
  return true;
}

int SeparateHands(const std::vector<Eigen::Vector3f>& points, const HandHistory& history,
                  int64_t frame, const HandOptions& options, std::vector<int>* labels) {
  CheckOneLabelPerPoint("SeparateHands", labels->size(), points.size());
  std::array<Eigen::Vector3d, 2> predicted;
  if (!options.separate || !PredictHand(history, 0, frame, options, &predicted[0]) ||
      !PredictHand(history, 1, frame, options, &predicted[1]))
    return 0;
  int changed = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const int label = (*labels)[i];
    const int hand = HandOfSegment(SegmentOfLabel(label));
    if (hand < 0) continue;
    const Eigen::Vector3d p = points[i].cast<double>();
    const double d_own = (p - predicted[hand]).squaredNorm();
    const double d_other = (p - predicted[1 - hand]).squaredNorm();
    if (d_other < d_own) {
      (*labels)[i] = LabelOf(SubjectOfLabel(label), hand == 0 ? kRHand : kLHand);
      ++changed;
    }
  }
  return changed;
}

void RecordHands(const std::vector<Eigen::Vector3f>& points,
                 const std::vector<int>& labels, int64_t frame,
                 const HandOptions& options, HandHistory* history) {
  CheckOneLabelPerPoint("RecordHands", labels.size(), points.size());
  if (!options.separate) return;  // only SeparateHands reads the history
  std::array<Eigen::Vector3d, 2> sum = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<int, 2> count = {0, 0};
  for (size_t i = 0; i < points.size(); ++i) {
    const int hand = HandOfSegment(SegmentOfLabel(labels[i]));
    if (hand < 0) continue;
    sum[hand] += points[i].cast<double>();
    ++count[hand];
  }
  for (int h = 0; h < 2; ++h) {
    if (count[h] < options.min_points) continue;
    auto& s = history->hands[h];
    s[1] = s[0];
    s[0].frame = frame;
    s[0].centroid = sum[h] / count[h];
  }
}

}  // namespace mkpose
