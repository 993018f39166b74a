// Human blobs (paper sec. 2): "we compute the three principal axes of inertia
// lengths and the convex hull volume [14] of each cluster. Then we track and
// label blobs with stable features as human if they compare to previously
// measured values."
#pragma once

#include <Eigen/Core>
#include <deque>
#include <string>
#include <vector>

#include "mkpose/cloud/cluster.h"

namespace mkpose {

class OptionRegistry;

struct BlobFeatures {
  int num_points = 0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  // Principal axes of inertia (eigenvectors of the points' covariance: for
  // points of equal mass the inertia tensor has the same axes), as columns,
  // major first.
  Eigen::Matrix3f axes = Eigen::Matrix3f::Identity();
  // Their lengths: the extent (max - min) of the points along each axis, major
  // first, metres; a standing person is ~1.7 x 0.5 x 0.3 m, ~1.7 x 1.6 x 0.3 m
  // in the T-pose.
  Eigen::Vector3f axis_lengths_m = Eigen::Vector3f::Zero();
  // Convex hull volume, m^3 (0 for fewer than 4 points or a flat blob).
  double hull_volume_m3 = 0;
  Eigen::Vector3f min = Eigen::Vector3f::Zero();  // world bounding box, metres
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
};

// Features of points[indices] (all points when indices is empty); the hull by
// PCL's ConvexHull (qhull) when with_hull.
BlobFeatures ComputeBlobFeatures(const std::vector<Eigen::Vector3f>& points,
                                 const std::vector<int>& indices, bool with_hull = true);
// pcl::ConvexHull's total volume of the points (0 when degenerate).
double ConvexHullVolumePcl(const std::vector<Eigen::Vector3f>& points);

struct BlobTrackerOptions {
  // Association: a track takes the nearest blob whose centroid is within this
  // distance of the track's (a walking person moves ~5 cm per 30 Hz frame set;
  // the centroid jumps further when an arm is raised).
  double gate_m = 0.4;
  // A human track whose centroid lies inside another track's blob's bounding
  // box grown by this margin has merged with it (two people in contact form
  // one cluster, sec. 1's subject-subject contact).
  double merge_box_margin_m = 0.10;
  // Frame sets a track survives without a blob.
  int max_missed = 15;
  // Stable: each axis length and the hull volume vary by at most
  // stable_rel_tol * their mean over the last stable_frames unmerged frame sets.
  int stable_frames = 5;
  double stable_rel_tol = 0.2;
  // "Compare to previously measured values": the ranges of a person standing,
  // from arms down to the T-pose (anthropometric adult sizes, with margins).
  int human_min_points = 200;
  double human_min_top_m = 1.2;  // the blob's highest point above the floor
  double human_max_top_m = 2.3;
  double human_max_bottom_m = 0.5;  // stands on the floor (feet low)
  double human_min_major_m = 1.0;   // axis lengths, major to minor
  double human_max_major_m = 2.6;
  double human_min_middle_m = 0.25;
  double human_max_middle_m = 2.4;
  double human_min_minor_m = 0.1;
  double human_max_minor_m = 1.2;
  double human_min_volume_m3 = 0.03;
  double human_max_volume_m3 = 2.0;
  // A person is far from convex: hull volume / product of the axis lengths is
  // ~0.3 in the T-pose and ~0.6 arms down, ~0.9-1 for a box such as a cabinet:
  // static boxy objects are never human.
  double human_max_fill = 0.8;
  // A human track must have moved its centroid this far from where it began
  // (0: no motion needed; a subject may hold the T-pose from the first frame).
  double min_motion_m = 0.0;
  void Register(OptionRegistry* r, const std::string& prefix);
  bool Check(std::string* why) const;
};

// One blob of a frame set as the tracker reports it.
struct TrackedBlob {
  int cluster = -1;   // index into the clusters passed to Update()
  int track_id = -1;  // its track (the lowest id when merged)
  std::vector<int>
      merged_with;           // the other tracks in this blob (merged people), ascending
  bool human = false;        // any of its tracks is human
  std::vector<int> indices;  // its points (the cluster's indices)
  BlobFeatures features;
  // When merged: the blob's points split by nearest track, parallel to
  // {track_id, merged_with...}; empty otherwise.
  std::vector<std::vector<int>> parts;
};

struct TrackState {
  int id = -1;
  bool human = false;
  bool merged = false;
  int age = 0;     // frame sets seen
  int missed = 0;  // consecutive frame sets without a blob
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f first_centroid = Eigen::Vector3f::Zero();
  double max_motion_m = 0;
  BlobFeatures reference;            // the features when it became human
  std::deque<BlobFeatures> history;  // last stable_frames unmerged features
};

class BlobTracker {
 public:
  // Throws OptionError when the options fail Check().
  explicit BlobTracker(const BlobTrackerOptions& options);
  // One frame set: the clusters of `points` (as EuclideanClusterer gives them).
  // Returns one TrackedBlob per cluster, in cluster order. Deterministic.
  // `features` (optional): ComputeBlobFeatures(points, clusters[b]) of each
  // cluster, made beforehand (they depend on that frame set alone; the
  // pipeline makes them on whichever thread has time).
  const std::vector<TrackedBlob>& Update(const std::vector<Eigen::Vector3f>& points,
                                         const Clusters& clusters,
                                         const std::vector<BlobFeatures>* features = nullptr);
  const std::vector<TrackedBlob>& blobs() const { return blobs_; }
  // Live tracks, by id.
  const std::vector<TrackState>& tracks() const { return tracks_; }
  int num_humans() const;  // human tracks that have a blob this frame set
  const BlobTrackerOptions& options() const { return options_; }

 private:
  bool LooksHuman(const TrackState& t) const;
  BlobTrackerOptions options_;
  std::vector<TrackState> tracks_;
  std::vector<TrackedBlob> blobs_;
  int next_id_ = 1;
};

}  // namespace mkpose
