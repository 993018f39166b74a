// The body vocabulary shared by every module: the 15 segments and 20 joints of
// FORMAT.md ("Segments and labels"), their adjacency, and label encoding.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace mkpose {

// Segment ids as in truth/ label images: 1..15, 0 = none.
enum Segment : int {
  kNoSegment = 0,
  kHead = 1,
  kTorso,
  kPelvis,
  kLUpperArm,
  kLForearm,
  kLHand,
  kRUpperArm,
  kRForearm,
  kRHand,
  kLThigh,
  kLShank,
  kLFoot,
  kRThigh,
  kRShank,
  kRFoot,
};
constexpr int kNumSegments = 15;

// Joint ids in the order of FORMAT.md's joint list.
enum Joint : int {
  kJHead = 0,
  kJNeck,
  kJTorso,
  kJPelvis,
  kJLShoulder,
  kJLElbow,
  kJLWrist,
  kJLHand,
  kJRShoulder,
  kJRElbow,
  kJRWrist,
  kJRHand,
  kJLHip,
  kJLKnee,
  kJLAnkle,
  kJLFoot,
  kJRHip,
  kJRKnee,
  kJRAnkle,
  kJRFoot,
};
constexpr int kNumJoints = 20;

const char* SegmentName(int segment);  // "Head", ..., "?" when out of range
const char* JointName(int joint);      // "Head", "Neck", ...
// -1 when the name is not one of FORMAT.md's joints.
int JointFromName(const std::string& name);

// True when a and b (1..15) are the same segment or adjacent in FORMAT.md's list.
bool SegmentsCompatible(int a, int b);

// True for the six arm segments (upper arms, forearms, hands).
constexpr bool IsArmSegment(int segment) {
  return segment >= kLUpperArm && segment <= kRHand;
}

// The parent segment in the kinematic tree rooted at the pelvis (kNoSegment for
// the pelvis), and the segment adjacency as FORMAT.md lists it.
int ParentSegment(int segment);

// Label image values: 0 background, else 16 * subject + segment.
constexpr int LabelOf(int subject, int segment) { return 16 * subject + segment; }
constexpr int SubjectOfLabel(int label) { return label / 16; }
constexpr int SegmentOfLabel(int label) { return label % 16; }

namespace internal {
// Parent of each segment (index = segment id), the tree ParentSegment() gives.
inline constexpr std::array<int, kNumSegments + 1> kParentSegment = {
    kNoSegment, kTorso,     kPelvis,   kNoSegment, kTorso,  kLUpperArm, kLForearm, kTorso,
    kRUpperArm, kRForearm, kPelvis,   kLThigh,    kLShank, kPelvis,    kRThigh,   kRShank};
// Bit b of kCompatibleSegments[a]: SegmentsCompatible(a, b), a and b in 0..15.
constexpr std::array<uint32_t, 16> CompatibleSegmentMasks() {
  std::array<uint32_t, 16> m{};
  for (int a = 0; a < 16; ++a)
    for (int b = 0; b < 16; ++b)
      if (a == b || kParentSegment[a] == b || kParentSegment[b] == a) m[a] |= 1u << b;
  return m;
}
inline constexpr std::array<uint32_t, 16> kCompatibleSegments = CompatibleSegmentMasks();
}  // namespace internal

// FORMAT.md's rule: an edge between two labelled points is invalid when they
// belong to different subjects or to segments neither the same nor adjacent.
// Labels are LabelOf() values; 0 (unknown) is never invalid. Inline: the graph
// refinement and the edge statistics ask it for every edge.
inline bool EdgeInvalid(int label_a, int label_b) {
  if (label_a == 0 || label_b == 0) return false;
  if (SubjectOfLabel(label_a) != SubjectOfLabel(label_b)) return true;
  return !((internal::kCompatibleSegments[SegmentOfLabel(label_a)] >>
            SegmentOfLabel(label_b)) & 1u);
}

// Invalid edges by the contact they cross (issue 6's statistics, per kind of
// self-contact): a cell per unordered pair of segments of one subject
// (ContactIndex = 16 * lower + higher segment) and cell 0 for an edge between
// two subjects. Only the cells of invalid pairs are ever counted.
constexpr int kNumContactCells = 256;
using ContactCounts = std::array<int64_t, kNumContactCells>;
// The cell of an invalid edge's two labels (LabelOf() values, both nonzero).
inline int ContactIndex(int label_a, int label_b) {
  if (SubjectOfLabel(label_a) != SubjectOfLabel(label_b)) return 0;
  const int a = SegmentOfLabel(label_a), b = SegmentOfLabel(label_b);
  return a < b ? 16 * a + b : 16 * b + a;
}
// "LForearm-RForearm" (lower segment first), "two subjects" for cell 0.
std::string ContactName(int index);

}  // namespace mkpose
