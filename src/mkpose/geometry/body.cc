#include "mkpose/geometry/body.h"

namespace mkpose {

namespace {
constexpr std::array<const char*, kNumSegments + 1> kSegmentNames = {
    "None",   "Head",    "Torso",  "Pelvis", "LUpperArm", "LForearm", "LHand", "RUpperArm",
    "RForearm", "RHand", "LThigh", "LShank", "LFoot",     "RThigh",   "RShank", "RFoot"};
constexpr std::array<const char*, kNumJoints> kJointNames = {
    "Head",   "Neck",   "Torso",  "Pelvis",    "LShoulder", "LElbow", "LWrist",
    "LHand",  "RShoulder", "RElbow", "RWrist", "RHand",     "LHip",   "LKnee",
    "LAnkle", "LFoot",  "RHip",   "RKnee",     "RAnkle",    "RFoot"};
}  // namespace

const char* SegmentName(int segment) {
  return segment >= 0 && segment <= kNumSegments ? kSegmentNames[segment] : "?";
}

std::string ContactName(int index) {
  if (index == 0) return "two subjects";
  return std::string(SegmentName(index / 16)) + "-" + SegmentName(index % 16);
}

const char* JointName(int joint) {
  return joint >= 0 && joint < kNumJoints ? kJointNames[joint] : "?";
}

int JointFromName(const std::string& name) {
  for (int j = 0; j < kNumJoints; ++j)
    if (name == kJointNames[j]) return j;
  return -1;
}

int ParentSegment(int segment) {
  return segment >= 1 && segment <= kNumSegments ? internal::kParentSegment[segment] : kNoSegment;
}

bool SegmentsCompatible(int a, int b) {
  if (a == b) return true;
  return ParentSegment(a) == b || ParentSegment(b) == a;
}

}  // namespace mkpose
