#include "mkpose/mvs/hands.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "mkpose/geometry/body.h"
#include "mkpose/util/error.h"

namespace mkpose {
namespace {

// A hand's points: a 5 x 5 grid, 2 cm apart, in the plane x = const, centred
// on (x, 0, 1.2) (an 8 cm hand seen flat).
void AddHand(double x, int label, std::vector<Eigen::Vector3f>* points,
             std::vector<int>* labels) {
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) {
      points->emplace_back(static_cast<float>(x), 0.02f * i, 1.2f + 0.02f * j);
      labels->push_back(label);
    }
}

// Sightings of both hands: LHand at x_left[k], RHand at x_right[k] in frame
// sets frames[k], recorded from 25 points each.
HandHistory Sighted(const std::vector<int64_t>& frames, const std::vector<double>& x_left,
                    const std::vector<double>& x_right, const HandOptions& options) {
  HandHistory h;
  for (size_t k = 0; k < frames.size(); ++k) {
    std::vector<Eigen::Vector3f> points;
    std::vector<int> labels;
    AddHand(x_left[k], kLHand, &points, &labels);
    AddHand(x_right[k], kRHand, &points, &labels);
    RecordHands(points, labels, frames[k], options, &h);
  }
  return h;
}

TEST(RecordHands, KeepsTheLastTwoCentroidsOfEachHand) {
  const HandOptions o;
  const HandHistory h = Sighted({3, 4, 5}, {-0.20, -0.15, -0.10}, {0.30, 0.30, 0.31}, o);
  EXPECT_EQ(h.hands[0][0].frame, 5);
  EXPECT_EQ(h.hands[0][1].frame, 4);
  EXPECT_NEAR(h.hands[0][0].centroid.x(), -0.10, 1e-6);
  EXPECT_NEAR(h.hands[0][0].centroid.z(), 1.2, 1e-6);
  EXPECT_NEAR(h.hands[0][1].centroid.x(), -0.15, 1e-6);
  EXPECT_NEAR(h.hands[1][0].centroid.x(), 0.31, 1e-6);
  // A hand with fewer points than min_points is not sighted: its history stays.
  HandOptions strict;
  strict.min_points = 26;
  HandHistory none = Sighted({3}, {0.0}, {0.3}, strict);
  EXPECT_EQ(none.hands[0][0].frame, -1);
  EXPECT_EQ(none.hands[1][0].frame, -1);
  // With separation off nothing reads the history, and nothing is recorded.
  HandOptions off;
  off.separate = false;
  const HandHistory unread = Sighted({3, 4}, {0.0, 0.0}, {0.3, 0.3}, off);
  EXPECT_EQ(unread.hands[0][0].frame, -1);
  EXPECT_EQ(unread.hands[1][0].frame, -1);
}

TEST(PredictHand, ConstantVelocityOverTheFrameGap) {
  const HandOptions o;  // max_gap_frames 3
  const HandHistory h = Sighted({4, 5}, {-0.15, -0.10}, {0.30, 0.30}, o);
  Eigen::Vector3d c;
  ASSERT_TRUE(PredictHand(h, 0, 6, o, &c));
  EXPECT_NEAR(c.x(), -0.05, 1e-6);
  ASSERT_TRUE(PredictHand(h, 0, 7, o, &c));  // two frame sets on: two steps
  EXPECT_NEAR(c.x(), 0.00, 1e-6);
  ASSERT_TRUE(PredictHand(h, 1, 6, o, &c));  // the right hand stands still
  EXPECT_NEAR(c.x(), 0.30, 1e-6);
  // Sightings two frame sets apart: the step is per frame set.
  const HandHistory sparse = Sighted({3, 5}, {-0.20, -0.10}, {0.3, 0.3}, o);
  ASSERT_TRUE(PredictHand(sparse, 0, 6, o, &c));
  EXPECT_NEAR(c.x(), -0.05, 1e-6);
  // Too long since the last sighting, or between the two; no second
  // sighting; a frame set that is not after the last.
  EXPECT_FALSE(PredictHand(h, 0, 9, o, &c));
  EXPECT_FALSE(PredictHand(Sighted({1, 5}, {-0.3, -0.1}, {0.3, 0.3}, o), 0, 6, o, &c));
  EXPECT_FALSE(PredictHand(Sighted({5}, {-0.1}, {0.3}, o), 0, 6, o, &c));
  EXPECT_FALSE(PredictHand(h, 0, 5, o, &c));
}

// The left hand moves right 5 cm per frame set towards the right hand, which
// rests at x = 0.12; the vote has given half of each hand's points the other
// hand's label (what the flow does where two hands overlap in every image).
TEST(SeparateHands, EachHandPointGoesToTheNearerPredictedHand) {
  const HandOptions o;
  const HandHistory h = Sighted({4, 5}, {-0.15, -0.10}, {0.12, 0.12}, o);
  std::vector<Eigen::Vector3f> points;
  std::vector<int> labels, truth;
  AddHand(0.01, kLHand, &points, &truth);  // the left hand has moved on to x = 0.01
  AddHand(0.12, kRHand, &points, &truth);
  labels = truth;
  for (size_t i = 0; i < labels.size(); i += 2)
    labels[i] = labels[i] == kLHand ? kRHand : kLHand;
  // A torso point and an unlabelled one stay as they are.
  points.emplace_back(0.0f, 0.2f, 1.2f);
  labels.push_back(kTorso);
  truth.push_back(kTorso);
  points.emplace_back(0.0f, 0.0f, 1.2f);
  labels.push_back(0);
  truth.push_back(0);
  std::vector<int> separated = labels;
  // Predicted: LHand at x = -0.05, RHand at 0.12; the boundary at x = 0.035,
  // so the whole left hand at 0.01 is nearer its own prediction.
  const int changed = SeparateHands(points, h, 6, o, &separated);
  EXPECT_EQ(separated, truth);
  EXPECT_EQ(changed, 25);  // 13 of the left hand's 25 points, 12 of the right's
  // Without the step the last centroids decide, and they put the left hand on
  // the wrong side: had it stood at x = -0.11, the left hand at 0.01 would be
  // nearer the right hand's 0.12, and all of it would become the right hand.
  std::vector<int> stepless = labels;
  SeparateHands(points, Sighted({4, 5}, {-0.11, -0.11}, {0.12, 0.12}, o), 6, o,
                &stepless);
  for (size_t i = 0; i < 25; ++i) EXPECT_EQ(stepless[i], kRHand) << i;
  // Without both predictions nothing changes.
  std::vector<int> unchanged = labels;
  EXPECT_EQ(SeparateHands(points, Sighted({5}, {-0.10}, {0.12}, o), 6, o, &unchanged), 0);
  EXPECT_EQ(unchanged, labels);
  HandOptions off;
  off.separate = false;
  EXPECT_EQ(SeparateHands(points, h, 6, off, &unchanged), 0);
  EXPECT_EQ(unchanged, labels);
}

// Labels keep their subject: worker 2's hands are relabelled as worker 2's.
TEST(SeparateHands, KeepsTheSubject) {
  const HandOptions o;
  const HandHistory h = Sighted({4, 5}, {-0.30, -0.30}, {0.30, 0.30}, o);
  const std::vector<Eigen::Vector3f> points = {{-0.3f, 0, 1.2f}, {0.3f, 0, 1.2f}};
  std::vector<int> labels = {LabelOf(1, kRHand), LabelOf(1, kLHand)};
  EXPECT_EQ(SeparateHands(points, h, 6, o, &labels), 2);
  EXPECT_EQ(labels, (std::vector<int>{LabelOf(1, kLHand), LabelOf(1, kRHand)}));
}

TEST(SeparateHands, SizesMustMatchAndOptionsAreChecked) {
  const HandOptions o;
  HandHistory h;
  std::vector<int> labels = {kLHand};
  EXPECT_THROW(SeparateHands({}, h, 1, o, &labels), std::invalid_argument);
  EXPECT_THROW(RecordHands({}, labels, 1, o, &h), std::invalid_argument);
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  HandOptions bad;
  bad.min_points = 0;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("min_points"), std::string::npos) << why;
  bad = HandOptions();
  bad.max_gap_frames = 0;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("max_gap_frames"), std::string::npos) << why;
}

}  // namespace
}  // namespace mkpose
