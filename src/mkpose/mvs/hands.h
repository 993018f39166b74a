// Keeping the two hands' labels apart where they meet (mkpose's addition to
// sec. 2.1). Where the hands pass each other, every camera's flow carries
// about half of each hand's previous labels onto the other hand: two small
// parts moving in opposite directions overlap in every image. The 3D motion
// does not: each hand's centroid moves on nearly as it moved one frame set
// before. So after the vote, each point labelled LHand or RHand goes to the
// hand whose predicted centroid (its centroid in the last vote, moved on by its
// last step: constant velocity) is nearer. The set of hand points stays the
// vote's; only which hand they are changes.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mkpose {

class OptionRegistry;

struct HandOptions {
  // Relabel the vote's hand points by the hands' predicted centroids.
  bool separate = true;
  // A hand's centroid is recorded only from at least this many points
  // labelled with it.
  int min_points = 10;
  // The prediction needs the hand's last two centroids at most this many
  // frame sets apart, and the last at most this many frame sets before the
  // current one (a longer gap: no prediction, the vote's labels stand).
  int max_gap_frames = 3;
  void Register(OptionRegistry* registry, const std::string& prefix);
  bool Check(std::string* why) const;
};

// One subject's hands as the last votes labelled them: per hand (0 LHand,
// 1 RHand) its last two centroids (world, metres) and their frame sets
// (-1: none).
struct HandHistory {
  struct Sighting {
    int64_t frame = -1;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  };
  std::array<std::array<Sighting, 2>, 2> hands;  // [hand][0: latest, 1: the one before]
};

// Hand `hand`'s centroid at frame set `frame`, extrapolated at constant
// velocity from its last two sightings; false when there are not two
// sightings within options.max_gap_frames (see HandOptions).
bool PredictHand(const HandHistory& history, int hand, int64_t frame,
                 const HandOptions& options, Eigen::Vector3d* centroid);

// Gives each point whose label (LabelOf(subject, segment)) is a hand the hand,
// of the same subject, whose predicted centroid is nearer (ties: the label
// stays). Nothing changes unless both hands are predicted. Returns the number
// of labels changed. `labels` has one entry per point (std::invalid_argument
// otherwise).
int SeparateHands(const std::vector<Eigen::Vector3f>& points, const HandHistory& history,
                  int64_t frame, const HandOptions& options, std::vector<int>* labels);

// Records frame set `frame`'s hands: each hand's centroid over the points
// labelled with it, when there are at least options.min_points of them (the
// latest sighting becomes the one before). Nothing with options.separate
// false: only SeparateHands reads the history.
void RecordHands(const std::vector<Eigen::Vector3f>& points,
                 const std::vector<int>& labels, int64_t frame,
                 const HandOptions& options, HandHistory* history);

}  // namespace mkpose
