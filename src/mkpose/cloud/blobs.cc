#include "mkpose/cloud/blobs.h"

#include <stdexcept>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/convex_hull.h>

// PCL's convex hull compiled here, on qhull directly: libpcl_surface's own
// instantiation would load VTK's fifteen libraries at every start of mkpose
// for it (bench/README.md, start-up).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <pcl/surface/impl/convex_hull.hpp>
#include <tuple>

#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

namespace {
// Below this minor extent a blob is flat: qhull would fail on it.
constexpr float kFlatM = 1e-3f;

bool InRange(double v, double lo, double hi) { return v >= lo && v <= hi; }

bool InBox(const Eigen::Vector3f& p, const BlobFeatures& f, float margin) {
  return (p.array() >= f.min.array() - margin).all() &&
         (p.array() <= f.max.array() + margin).all();
}
}  // namespace

double ConvexHullVolumePcl(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 4) return 0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    (*cloud)[i] = pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z());
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setInputCloud(cloud);
  hull.setDimension(3);
  // Not setComputeAreaVolume(true): PCL then hands qhull stderr as its output
  // file and qhull prints its statistics for every hull. The volume of the
  // closed triangulated hull is the sum of the signed tetrahedra from its
  // centroid (divergence theorem), which is what qhull computes too.
  pcl::PointCloud<pcl::PointXYZ> vertices;
  std::vector<pcl::Vertices> polygons;
  hull.reconstruct(vertices, polygons);
  if (vertices.empty() || polygons.empty()) return 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : vertices) c += v.getVector3fMap().cast<double>();
  c /= static_cast<double>(vertices.size());
  double volume = 0;
  for (const pcl::Vertices& poly : polygons) {
    // Fan-triangulate each facet (qhull gives triangles with "Qt").
    const auto& id = poly.vertices;
    for (size_t k = 1; k + 1 < id.size(); ++k) {
      const Eigen::Vector3d a = vertices[id[0]].getVector3fMap().cast<double>() - c;
      const Eigen::Vector3d b = vertices[id[k]].getVector3fMap().cast<double>() - c;
      const Eigen::Vector3d d = vertices[id[k + 1]].getVector3fMap().cast<double>() - c;
      volume += std::abs(a.dot(b.cross(d))) / 6.0;
    }
  }
  return volume;
}

BlobFeatures ComputeBlobFeatures(const std::vector<Eigen::Vector3f>& points,
                                 const std::vector<int>& indices, bool with_hull) {
  BlobFeatures f;
  const bool all = indices.empty();
  const int n = all ? static_cast<int>(points.size()) : static_cast<int>(indices.size());
  f.num_points = n;
  if (n == 0) return f;
  auto at = [&](int k) -> const Eigen::Vector3f& { return points[all ? k : indices[k]]; };
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  f.min = f.max = at(0);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3f& p = at(k);
    sum += p.cast<double>();
    f.min = f.min.cwiseMin(p);
    f.max = f.max.cwiseMax(p);
  }
  const Eigen::Vector3d mean = sum / n;
  f.centroid = mean.cast<float>();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d d = at(k).cast<double>() - mean;
    cov += d * d.transpose();
  }
  cov /= n;
  // Eigen sorts eigenvalues ascending: reverse for major first. Signs are made
  // definite (largest component positive) so that the axes are reproducible.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Matrix3d axes;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d e = eig.eigenvectors().col(2 - a);
    Eigen::Index big;
    e.cwiseAbs().maxCoeff(&big);
    if (e[big] < 0) e = -e;
    axes.col(a) = e;
  }
  f.axes = axes.cast<float>();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d q = axes.transpose() * (at(k).cast<double>() - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  f.axis_lengths_m = (hi - lo).cast<float>();
  if (with_hull && n >= 4 && f.axis_lengths_m[2] > kFlatM) {
    if (all) {
      f.hull_volume_m3 = ConvexHullVolumePcl(points);
    } else {
      std::vector<Eigen::Vector3f> sub(n);
      for (int k = 0; k < n; ++k) sub[k] = at(k);
      f.hull_volume_m3 = ConvexHullVolumePcl(sub);
    }
  }
  return f;
}

void BlobTrackerOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".gate_m", &gate_m,
         "max centroid distance of a track to its next blob, m");
  r->Add(
      prefix + ".merge_box_margin_m", &merge_box_margin_m,
      "a human track inside another blob's box grown by this margin merged with it, m");
  r->Add(prefix + ".max_missed", &max_missed,
         "frame sets a track survives without a blob");
  r->Add(prefix + ".stable_frames", &stable_frames,
         "frame sets over which features must be stable to label a blob human");
  r->Add(prefix + ".stable_rel_tol", &stable_rel_tol,
         "stable: each feature's spread <= this fraction of its mean");
  r->Add(prefix + ".human_min_points", &human_min_points, "human blob: minimum points");
  r->Add(prefix + ".human_min_top_m", &human_min_top_m,
         "human blob: lowest top height, m");
  r->Add(prefix + ".human_max_top_m", &human_max_top_m,
         "human blob: highest top height, m");
  r->Add(prefix + ".human_max_bottom_m", &human_max_bottom_m,
         "human blob: highest bottom (feet) height, m");
  r->Add(prefix + ".human_min_major_m", &human_min_major_m,
         "human blob: major axis min, m");
  r->Add(prefix + ".human_max_major_m", &human_max_major_m,
         "human blob: major axis max, m");
  r->Add(prefix + ".human_min_middle_m", &human_min_middle_m,
         "human blob: middle axis min, m");
  r->Add(prefix + ".human_max_middle_m", &human_max_middle_m,
         "human blob: middle axis max, m");
  r->Add(prefix + ".human_min_minor_m", &human_min_minor_m,
         "human blob: minor axis min, m");
  r->Add(prefix + ".human_max_minor_m", &human_max_minor_m,
         "human blob: minor axis max, m");
  r->Add(prefix + ".human_min_volume_m3", &human_min_volume_m3,
         "human blob: convex hull volume min, m^3");
  r->Add(prefix + ".human_max_volume_m3", &human_max_volume_m3,
         "human blob: convex hull volume max, m^3");
  r->Add(prefix + ".human_max_fill", &human_max_fill,
         "human blob: max hull volume / product of axis lengths (boxes are ~1)");
  r->Add(prefix + ".min_motion_m", &min_motion_m,
         "human track: min centroid displacement since it began, m (0: none)");
}

bool BlobTrackerOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GT(gate_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(merge_box_margin_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(max_missed, 0);
  MKPOSE_CHECK_OPTION_GE(stable_frames, 1);
  MKPOSE_CHECK_OPTION_GE(stable_rel_tol, 0.0);
  MKPOSE_CHECK_OPTION_GE(human_min_points, 0);
  MKPOSE_CHECK_OPTION(human_max_top_m >= human_min_top_m, human_max_top_m,
                      ">= human_min_top_m");
  MKPOSE_CHECK_OPTION(human_max_major_m >= human_min_major_m, human_max_major_m,
                      ">= human_min_major_m");
  MKPOSE_CHECK_OPTION(human_max_middle_m >= human_min_middle_m, human_max_middle_m,
                      ">= human_min_middle_m");
  MKPOSE_CHECK_OPTION(human_max_minor_m >= human_min_minor_m, human_max_minor_m,
                      ">= human_min_minor_m");
  MKPOSE_CHECK_OPTION(human_max_volume_m3 >= human_min_volume_m3, human_max_volume_m3,
                      ">= human_min_volume_m3");
  MKPOSE_CHECK_OPTION_GT(human_max_fill, 0.0);
  MKPOSE_CHECK_OPTION_GE(min_motion_m, 0.0);
  return true;
}

BlobTracker::BlobTracker(const BlobTrackerOptions& options) : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw OptionError("blob tracker: " + why);
}

int BlobTracker::num_humans() const {
  int n = 0;
  for (const TrackState& t : tracks_) n += t.human && t.missed == 0;
  return n;
}

bool BlobTracker::LooksHuman(const TrackState& t) const {
  const BlobTrackerOptions& o = options_;
  if (static_cast<int>(t.history.size()) < o.stable_frames) return false;
  if (t.max_motion_m < o.min_motion_m) return false;
  double lo[4], hi[4], sum[4] = {0, 0, 0, 0};
  for (int k = 0; k < 4; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
  }
  for (const BlobFeatures& f : t.history) {
    if (f.num_points < o.human_min_points) return false;
    if (!InRange(f.max.z(), o.human_min_top_m, o.human_max_top_m)) return false;
    if (f.min.z() > o.human_max_bottom_m) return false;
    const Eigen::Vector3f& a = f.axis_lengths_m;
    if (!InRange(a[0], o.human_min_major_m, o.human_max_major_m) ||
        !InRange(a[1], o.human_min_middle_m, o.human_max_middle_m) ||
        !InRange(a[2], o.human_min_minor_m, o.human_max_minor_m) ||
        !InRange(f.hull_volume_m3, o.human_min_volume_m3, o.human_max_volume_m3))
      return false;
    const double box = static_cast<double>(a[0]) * a[1] * a[2];
    if (f.hull_volume_m3 > o.human_max_fill * box) return false;
    const double v[4] = {a[0], a[1], a[2], f.hull_volume_m3};
    for (int k = 0; k < 4; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
      sum[k] += v[k];
    }
  }
  const double n = static_cast<double>(t.history.size());
  for (int k = 0; k < 4; ++k)
    if (hi[k] - lo[k] > o.stable_rel_tol * sum[k] / n) return false;
  return true;
}

const std::vector<TrackedBlob>& BlobTracker::Update(
    const std::vector<Eigen::Vector3f>& points, const Clusters& clusters,
    const std::vector<BlobFeatures>* features) {
  const int nb = static_cast<int>(clusters.size());
  const int nt = static_cast<int>(tracks_.size());
  if (features != nullptr && static_cast<int>(features->size()) != nb)
    throw std::invalid_argument("BlobTracker::Update: " + std::to_string(features->size()) +
                                " features for " + std::to_string(nb) + " clusters");
  blobs_.assign(nb, TrackedBlob());
  for (int b = 0; b < nb; ++b) {
    blobs_[b].cluster = b;
    blobs_[b].indices = clusters[b];
    blobs_[b].features =
        features ? (*features)[b] : ComputeBlobFeatures(points, clusters[b], true);
  }
  // 1. Greedy one-to-one association by centroid distance within the gate
  //    (ties by track id, then cluster index: deterministic).
  std::vector<std::tuple<float, int, int>> pairs;
  for (int t = 0; t < nt; ++t)
    for (int b = 0; b < nb; ++b) {
      const float d = (tracks_[t].centroid - blobs_[b].features.centroid).norm();
      if (d <= options_.gate_m) pairs.emplace_back(d, t, b);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> track_blob(nt, -1);
  std::vector<std::vector<int>> owners(nb);
  for (const auto& [d, t, b] : pairs) {
    if (track_blob[t] >= 0 || !owners[b].empty()) continue;
    track_blob[t] = b;
    owners[b].push_back(t);
  }
  // 2. A track left over whose centroid lies in a blob's grown box: that blob
  //    (e.g. its centroid jumped with a raised arm), or, when the blob is
  //    taken, a merge with its owner; only human tracks merge, so that a noise
  //    track is not kept alive inside a person.
  const float margin = static_cast<float>(options_.merge_box_margin_m);
  for (int t = 0; t < nt; ++t) {
    if (track_blob[t] >= 0) continue;
    int best = -1;
    float best_d = std::numeric_limits<float>::infinity();
    for (int b = 0; b < nb; ++b) {
      if (!InBox(tracks_[t].centroid, blobs_[b].features, margin)) continue;
      if (!owners[b].empty() && !tracks_[t].human) continue;
      const float d = (tracks_[t].centroid - blobs_[b].features.centroid).norm();
      if (d < best_d) {
        best_d = d;
        best = b;
      }
    }
    if (best < 0) continue;
    track_blob[t] = best;
    owners[best].push_back(t);
  }
  // 3. Update tracks and fill the report.
  for (int b = 0; b < nb; ++b) {
    TrackedBlob& blob = blobs_[b];
    std::vector<int>& own = owners[b];
    if (own.empty()) continue;
    std::sort(own.begin(), own.end());  // track order is id order
    if (own.size() == 1) {
      TrackState& t = tracks_[own[0]];
      t.centroid = blob.features.centroid;
      t.merged = false;
      t.history.push_back(blob.features);
      while (static_cast<int>(t.history.size()) > options_.stable_frames)
        t.history.pop_front();
    } else {
      // Merged: split the points by nearest track (a few k-means steps seeded
      // at the tracks' last centroids); each track follows its part, its shape
      // features stay those from before the merge.
      const int k = static_cast<int>(own.size());
      std::vector<Eigen::Vector3f> seeds(k);
      for (int j = 0; j < k; ++j) seeds[j] = tracks_[own[j]].centroid;
      blob.parts.assign(k, {});
      for (int iter = 0; iter < 4; ++iter) {
        for (auto& p : blob.parts) p.clear();
        for (int i : blob.indices) {
          int best = 0;
          float best_d = std::numeric_limits<float>::infinity();
          for (int j = 0; j < k; ++j) {
            const float d = (points[i] - seeds[j]).squaredNorm();
            if (d < best_d) {
              best_d = d;
              best = j;
            }
          }
          blob.parts[best].push_back(i);
        }
        for (int j = 0; j < k; ++j) {
          if (blob.parts[j].empty()) continue;
          Eigen::Vector3d s = Eigen::Vector3d::Zero();
          for (int i : blob.parts[j]) s += points[i].cast<double>();
          seeds[j] = (s / static_cast<double>(blob.parts[j].size())).cast<float>();
        }
      }
      for (int j = 0; j < k; ++j) {
        tracks_[own[j]].centroid = seeds[j];
        tracks_[own[j]].merged = true;
      }
    }
    for (int t : own) {
      TrackState& s = tracks_[t];
      ++s.age;
      s.missed = 0;
      s.max_motion_m =
          std::max<double>(s.max_motion_m, (s.centroid - s.first_centroid).norm());
      if (!s.human && !s.merged && LooksHuman(s)) {
        s.human = true;
        s.reference = s.history.back();
      }
    }
    blob.track_id = tracks_[own[0]].id;
    for (size_t j = 1; j < own.size(); ++j)
      blob.merged_with.push_back(tracks_[own[j]].id);
    for (int t : own) blob.human = blob.human || tracks_[t].human;
  }
  // 4. Tracks without a blob age out.
  std::vector<TrackState> kept;
  kept.reserve(tracks_.size() + nb);
  for (int t = 0; t < nt; ++t) {
    if (track_blob[t] < 0 && ++tracks_[t].missed > options_.max_missed) continue;
    kept.push_back(std::move(tracks_[t]));
  }
  tracks_ = std::move(kept);
  // 5. New tracks for blobs nobody took, in cluster order (ids ascending).
  for (int b = 0; b < nb; ++b) {
    if (!owners[b].empty()) continue;
    TrackState s;
    s.id = next_id_++;
    s.age = 1;
    s.centroid = s.first_centroid = blobs_[b].features.centroid;
    s.history.push_back(blobs_[b].features);
    if (LooksHuman(s)) {
      s.human = true;
      s.reference = s.history.back();
    }
    blobs_[b].track_id = s.id;
    blobs_[b].human = s.human;
    tracks_.push_back(std::move(s));
  }
  return blobs_;
}

}  // namespace mkpose
