#include "mkpose/mvs/vote.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mkpose/geometry/body.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

void VoteOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".search_radius_px", &search_radius_px,
         "a camera votes when the nearest moved previous point is this close (sec. 2.1: "
         "15)");
  r->Add(prefix + ".px_per_flow_frame", &px_per_flow_frame,
         "plus this much per flow frame used (sec. 2.1: 2)");
  r->Add(
      prefix + ".max_fallback_distance_m", &max_fallback_distance_m,
      "no vote: the closest previous capsule in 3D if within this distance (sec. 2.1)");
  r->Add(prefix + ".visibility_test", &visibility_test,
         "only cameras that see a point vote (depth image z-test or point z-buffer)");
  r->Add(prefix + ".zbuffer_cell_px", &zbuffer_cell_px, "z-buffer cell size, px");
  r->Add(prefix + ".zbuffer_tolerance_m", &zbuffer_tolerance_m,
         "a point is hidden when another one is this much nearer in its z-buffer cell");
  r->Add(prefix + ".depth_tolerance_m", &depth_tolerance_m,
         "a point is hidden when the view's depth image is this much nearer");
  r->Add(prefix + ".max_depth_difference_m", &max_depth_difference_m,
         "a camera votes only for moved points this near the current point in depth, m "
         "(0: off, image distance only)");
  r->Add(prefix + ".max_vote_excess_m", &max_vote_excess_m,
         "a vote for a segment whose previous capsule is this much farther than the "
         "closest one is dropped, m (0: off)");
  r->Add(prefix + ".contested_unlabelled", &contested_unlabelled,
         "cameras voting for non-adjacent segments leave the point unlabelled "
         "(not in the paper: there the majority wins)");
  r->Add(prefix + ".grid_cell_px", &grid_cell_px,
         "cell of the moved-point search grid, px");
}

bool VoteOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(search_radius_px, 0.0);
  MKPOSE_CHECK_OPTION_GE(px_per_flow_frame, 0.0);
  MKPOSE_CHECK_OPTION_GE(max_fallback_distance_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(zbuffer_cell_px, 1);
  MKPOSE_CHECK_OPTION_GE(zbuffer_tolerance_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(depth_tolerance_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(max_depth_difference_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(max_vote_excess_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(grid_cell_px, 1);
  return true;
}

const char* ToString(VoteOutcome outcome) {
  switch (outcome) {
    case VoteOutcome::kUnambiguous:
      return "unambiguous";
    case VoteOutcome::kTie:
      return "tie";
    case VoteOutcome::kFallback3d:
      return "fallback_3d";
    case VoteOutcome::kUnlabelled:
      return "unlabelled";
  }
  return "?";
}

PixelGrid::PixelGrid(const std::vector<Eigen::Vector2f>& points, int width, int height,
                     int cell_px)
    : empty_(points.empty()), cell_(std::max(1, cell_px)) {
  nx_ = std::max(1, (width + cell_ - 1) / cell_ + 1);
  ny_ = std::max(1, (height + cell_ - 1) / cell_ + 1);
  cell_start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
  std::vector<int> cell_of(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const int cx = std::clamp(
        static_cast<int>(std::floor((points[i].x() + 0.5f) / cell_)), 0, nx_ - 1);
    const int cy = std::clamp(
        static_cast<int>(std::floor((points[i].y() + 0.5f) / cell_)), 0, ny_ - 1);
    cell_of[i] = cy * nx_ + cx;
    ++cell_start_[cell_of[i] + 1];
  }
  for (size_t c = 0; c + 1 < cell_start_.size(); ++c)
    cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(points.size());
  sorted_points_.resize(points.size());
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < points.size(); ++i) {
    const int k = fill[cell_of[i]]++;
    sorted_[k] = static_cast<int>(i);
    sorted_points_[k] = points[i];
  }
}

int PixelGrid::Nearest(const Eigen::Vector2f& q, float radius, float* dist_px) const {
  return NearestIf(
      q, radius, [](int) { return true; }, dist_px);
}

namespace {

using Projection = ImageProjection;

bool HasDepth(const ImageF* depth) { return depth != nullptr && !depth->empty(); }

// Votes (label, count) naming segments neither the same nor adjacent.
bool Split(const std::vector<std::pair<int, int>>& tally) {
  for (size_t a = 0; a < tally.size(); ++a)
    for (size_t b = a + 1; b < tally.size(); ++b)
      if (EdgeInvalid(tally[a].first, tally[b].first)) return true;
  return false;
}

// lround() for x > -0.5 without the libm call: the fraction x - trunc(x) is
// exact in float.
int RoundPixel(float x) {
  const int i = static_cast<int>(x);
  return x - static_cast<float>(i) >= 0.5f ? i + 1 : i;
}

// A camera's projection in single precision (the voting's pixel gates are
// 15 px wide; float is ~1e-4 px from the double CameraModel::Project).
struct FloatCamera {
  Eigen::Matrix3f R;
  Eigen::Vector3f t;
  float fx, fy, cx, cy, skew;
  float dist[5];
  float width, height;
  FloatCamera(const CameraModel& c, const Eigen::Isometry3d& from_world)
      : R(from_world.linear().cast<float>()),
        t(from_world.translation().cast<float>()),
        fx(static_cast<float>(c.K(0, 0))),
        fy(static_cast<float>(c.K(1, 1))),
        cx(static_cast<float>(c.K(0, 2))),
        cy(static_cast<float>(c.K(1, 2))),
        skew(static_cast<float>(c.K(0, 1))),
        dist{static_cast<float>(c.dist[0]), static_cast<float>(c.dist[1]),
             static_cast<float>(c.dist[2]), static_cast<float>(c.dist[3]),
             static_cast<float>(c.dist[4])},
        width(static_cast<float>(c.width)),
        height(static_cast<float>(c.height)) {}
  // False behind the camera.
  bool Project(const Eigen::Vector3f& world, Eigen::Vector2f* uv, float* z) const {
    const Eigen::Vector3f p = R * world + t;
    if (!(p.z() > 0)) return false;
    const float iz = 1.f / p.z();
    float xd, yd;
    DistortNormalizedXY(dist, p.x() * iz, p.y() * iz, &xd, &yd);
    *uv = Eigen::Vector2f(fx * xd + skew * yd + cx, fy * yd + cy);
    *z = p.z();
    return true;
  }
  bool InImage(const Eigen::Vector2f& uv) const {
    return uv.x() >= -0.5f && uv.y() >= -0.5f && uv.x() < width - 0.5f &&
           uv.y() < height - 0.5f;
  }
};

std::vector<Projection> ProjectAll(const std::vector<Eigen::Vector3f>& points,
                                   const CameraModel& camera,
                                   const Eigen::Isometry3d& from_world) {
  const FloatCamera cam(camera, from_world);
  std::vector<Projection> out(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    Projection& o = out[i];
    // Behind the camera: the default, not in the image.
    if (cam.Project(points[i], &o.uv, &o.z)) o.in_image = cam.InImage(o.uv);
  }
  return out;
}

std::vector<uint8_t> Visible(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<Projection>& proj,
                             const std::vector<int>& own_views, int camera_index,
                             const VoteCamera& camera, const ImageF* depth,
                             const VoteOptions& o) {
  std::vector<uint8_t> visible(points.size(), 0);
  for (size_t i = 0; i < points.size(); ++i) visible[i] = proj[i].in_image;
  if (!o.visibility_test) return visible;
  auto own = [&](size_t i) {
    return i < own_views.size() && own_views[i] == camera_index;
  };
  if (HasDepth(depth)) {
    // z-test against the view's depth image, in the IR camera whose image it is.
    const FloatCamera ir(camera.ir, camera.ir_from_world);
    const float tolerance = static_cast<float>(o.depth_tolerance_m);
    for (size_t i = 0; i < points.size(); ++i) {
      if (!visible[i] || own(i)) continue;
      Eigen::Vector2f uv;
      float z;
      if (!ir.Project(points[i], &uv, &z)) continue;
      if (!(uv.x() > -0.5f && uv.y() > -0.5f && uv.x() < depth->width - 0.5f &&
            uv.y() < depth->height - 0.5f))
        continue;  // no evidence
      const int u = RoundPixel(uv.x()), v = RoundPixel(uv.y());
      const float d = depth->at(u, v);
      // Invalid depth (shadow, edge) is no evidence of an occluder.
      if (d > 0 && d < z - tolerance) visible[i] = 0;
    }
    return visible;
  }
  // z-buffer of the point set itself.
  const int cell = o.zbuffer_cell_px;
  const int nx = camera.rgb.width / cell + 1, ny = camera.rgb.height / cell + 1;
  std::vector<float> zmin(static_cast<size_t>(nx) * ny,
                          std::numeric_limits<float>::infinity());
  auto cell_of = [&](const Eigen::Vector2f& uv) {
    const int cx = std::clamp(static_cast<int>((uv.x() + 0.5f) / cell), 0, nx - 1);
    const int cy = std::clamp(static_cast<int>((uv.y() + 0.5f) / cell), 0, ny - 1);
    return cy * nx + cx;
  };
  for (size_t i = 0; i < points.size(); ++i)
    if (proj[i].in_image) {
      float& z = zmin[cell_of(proj[i].uv)];
      z = std::min(z, proj[i].z);
    }
  for (size_t i = 0; i < points.size(); ++i)
    if (visible[i] && !own(i) &&
        proj[i].z > zmin[cell_of(proj[i].uv)] + o.zbuffer_tolerance_m)
      visible[i] = 0;
  return visible;
}

void CheckOptions(const VoteOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw OptionError("mvs: " + why);
}

}  // namespace

std::vector<uint8_t> VisibleInCamera(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<int>& own_views, int camera_index,
                                     const VoteCamera& camera, const ImageF* depth,
                                     const VoteOptions& options) {
  CheckOptions(options);
  return Visible(points, ProjectAll(points, camera.rgb, camera.rgb_from_world), own_views,
                 camera_index, camera, depth, options);
}

MultiViewVoter::MultiViewVoter(const VoteOptions& options) : options_(options) {
  CheckOptions(options);
}

void MultiViewVoter::SetPrevious(const std::vector<VoteCamera>& cameras,
                                 int64_t previous_frame, int64_t current_frame,
                                 const std::vector<Eigen::Vector3f>& points,
                                 const std::vector<int>& labels,
                                 const std::vector<int>& views,
                                 const std::vector<SubjectCapsules>& posture,
                                 const std::vector<CameraProjections>* reuse) {
  if (labels.size() != points.size())
    throw std::invalid_argument(
        "MultiViewVoter::SetPrevious: " + std::to_string(labels.size()) + " labels for " +
        std::to_string(points.size()) + " points");
  posture_ = posture;
  previous_points_ = static_cast<int>(points.size());
  previous_labelled_ = static_cast<int>(
      std::count_if(labels.begin(), labels.end(), [](int l) { return l != 0; }));
  views_.clear();
  views_.resize(cameras.size());
  for (size_t k = 0; k < cameras.size(); ++k) {
    View& view = views_[k];
    view.camera = cameras[k];
    const VoteCamera& cam = cameras[k];
    const FlowChain* chain = cam.flow;
    view.stats.has_flow = chain != nullptr && chain->latest_frame() == current_frame &&
                          chain->Has(previous_frame);
    if (!view.stats.has_flow) continue;
    if (chain->width() != cam.rgb.width || chain->height() != cam.rgb.height)
      throw std::invalid_argument(
          "MultiViewVoter: camera " + std::to_string(k) + " is " +
          std::to_string(cam.rgb.width) + "x" + std::to_string(cam.rgb.height) +
          " but its flow images are " + std::to_string(chain->width()) + "x" +
          std::to_string(chain->height()));
    const CameraProjections* again =
        reuse != nullptr && k < reuse->size() ? &(*reuse)[k] : nullptr;
    if (again != nullptr &&
        !(again->valid && again->depth_test == HasDepth(cam.depth_previous) &&
          again->points.size() == points.size() && again->visible.size() == points.size()))
      again = nullptr;
    std::vector<Projection> own_proj;
    std::vector<uint8_t> own_visible;
    if (again == nullptr) {
      own_proj = ProjectAll(points, cam.rgb, cam.rgb_from_world);
      // All previous points occlude; only labelled visible ones are moved (sec. 2.1).
      own_visible = Visible(points, own_proj, views, static_cast<int>(k), cam,
                            cam.depth_previous, options_);
    }
    const std::vector<Projection>& proj = again ? again->points : own_proj;
    const std::vector<uint8_t>& visible = again ? again->visible : own_visible;
    // The labelled visible points' pixels and, by their index, their label
    // and depth once the flow has moved them.
    std::vector<Eigen::Vector2f> uv;
    std::vector<int> uv_sources;
    for (size_t i = 0; i < points.size(); ++i)
      if (labels[i] != 0 && visible[i]) {
        uv.push_back(proj[i].uv);
        uv_sources.push_back(static_cast<int>(i));
      }
    std::vector<uint8_t> valid;
    view.stats.flow_frames = chain->MoveAll(previous_frame, &uv, &valid);
    view.stats.gate_px =
        options_.search_radius_px + options_.px_per_flow_frame * view.stats.flow_frames;
    std::vector<Eigen::Vector2f> moved;
    for (size_t i = 0; i < uv.size(); ++i)
      if (valid[i]) {
        const int source = uv_sources[i];
        moved.push_back(uv[i]);
        view.labels.push_back(labels[source]);
        view.depths.push_back(proj[source].z);
        view.sources.push_back(source);
      }
    view.stats.previous_moved = static_cast<int>(moved.size());
    view.grid = PixelGrid(moved, cam.rgb.width, cam.rgb.height, options_.grid_cell_px);
  }
}

VoteResult MultiViewVoter::Vote(const std::vector<Eigen::Vector3f>& points,
                                const std::vector<int>& views) const {
  VoteResult result;
  const size_t n = points.size();
  result.labels.assign(n, 0);
  result.outcome.assign(n, VoteOutcome::kUnlabelled);
  result.split.assign(n, 0);
  VoteStats& s = result.stats;
  s.points = static_cast<int>(n);
  s.previous_points = previous_points_;
  s.previous_labelled = previous_labelled_;
  s.cameras.resize(views_.size());
  // votes[i * K + k]: camera k's vote for point i (0: none).
  const size_t K = views_.size();
  std::vector<int>& votes = result.camera_votes;
  votes.assign(n * K, 0);
  result.camera_sources.assign(n * K, -1);
  result.projections.resize(K);
  for (size_t k = 0; k < K; ++k) {
    const View& view = views_[k];
    CameraVoteStats& cs = s.cameras[k];
    cs = view.stats;
    if (!view.stats.has_flow) continue;
    CameraProjections& cp = result.projections[k];
    cp.valid = true;
    cp.depth_test = HasDepth(view.camera.depth_current);
    cp.points = ProjectAll(points, view.camera.rgb, view.camera.rgb_from_world);
    cp.visible = Visible(points, cp.points, views, static_cast<int>(k), view.camera,
                         view.camera.depth_current, options_);
    const std::vector<Projection>& proj = cp.points;
    const std::vector<uint8_t>& visible = cp.visible;
    const float gate = static_cast<float>(view.stats.gate_px);
    const float max_dz = static_cast<float>(options_.max_depth_difference_m);
    for (size_t i = 0; i < n; ++i) {
      if (!visible[i]) continue;
      ++cs.current_visible;
      const float z = proj[i].z;
      const int j =
          max_dz > 0 ? view.grid.NearestIf(
                           proj[i].uv, gate,
                           [&](int m) { return std::abs(view.depths[m] - z) <= max_dz; })
                     : view.grid.Nearest(proj[i].uv, gate);
      if (j < 0) continue;  // sec. 2.1: "otherwise the camera does not vote"
      votes[i * K + k] = view.labels[j];
      result.camera_sources[i * K + k] = view.sources[j];
      ++cs.votes;
    }
  }
  std::vector<std::pair<int, int>> tally;  // (label, count)
  std::vector<int> tied;
  std::vector<std::pair<int, double>> surface;  // (label, surface distance) per capsule
  const bool check_excess = options_.max_vote_excess_m > 0 && !posture_.empty();
  for (size_t i = 0; i < n; ++i) {
    tally.clear();
    double nearest = std::numeric_limits<double>::infinity();
    if (check_excess) {
      surface.clear();
      const Eigen::Vector3d p = points[i].cast<double>();
      for (const SubjectCapsules& subject : posture_)
        for (const Capsule& c : subject.capsules) {
          const double d = std::max(0.0, PointSegmentDistance(p, c.a, c.b) - c.radius);
          if (!std::isfinite(d)) continue;
          surface.emplace_back(LabelOf(subject.subject, c.segment), d);
          nearest = std::min(nearest, d);
        }
    }
    for (size_t k = 0; k < K; ++k) {
      const int l = votes[i * K + k];
      if (l == 0) continue;
      if (check_excess && std::isfinite(nearest)) {
        // The voted segment's capsule far beyond the closest one: a label
        // that spilled across a contact, not a plausible motion.
        double dl = std::numeric_limits<double>::infinity();
        for (const auto& [label, d] : surface)
          if (label == l) dl = std::min(dl, d);
        if (std::isfinite(dl) && dl - nearest > options_.max_vote_excess_m) continue;
      }
      auto it = std::find_if(tally.begin(), tally.end(),
                             [l](const auto& t) { return t.first == l; });
      if (it == tally.end())
        tally.emplace_back(l, 1);
      else
        ++it->second;
    }
    if (tally.empty()) {
      // sec. 2.1: "If a point has no votes, then the closest segment in 3D is
      // chosen as long as it is within a maximum distance."
      SegmentDistance d;
      const int l = ClosestSegment(points[i], posture_, {}, &d);
      if (l != 0 && d.surface_m <= options_.max_fallback_distance_m) {
        result.labels[i] = l;
        result.outcome[i] = VoteOutcome::kFallback3d;
        ++s.fallback_3d;
      } else {
        ++s.unlabelled;
      }
      continue;
    }
    result.split[i] = Split(tally);
    if (options_.contested_unlabelled && result.split[i]) {
      ++s.unlabelled;
      continue;
    }
    int most = 0;
    for (const auto& t : tally) most = std::max(most, t.second);
    tied.clear();
    for (const auto& t : tally)
      if (t.second == most) tied.push_back(t.first);
    std::sort(tied.begin(), tied.end());
    if (tied.size() == 1) {
      result.labels[i] = tied[0];
      result.outcome[i] = VoteOutcome::kUnambiguous;
      ++s.unambiguous;
    } else {
      // sec. 2.1: "In the case of a tie, the closest segment in 3D is chosen from
      // among the candidates" (the previous posture's capsules; the lowest label
      // when none of them has a capsule).
      const int l = ClosestSegment(points[i], posture_, tied);
      result.labels[i] = l != 0 ? l : tied[0];
      result.outcome[i] = VoteOutcome::kTie;
      ++s.tie;
    }
  }
  return result;
}

std::vector<int> ConfidentLabels(const VoteResult& vote) {
  std::vector<int> out(vote.labels.size(), 0);
  for (size_t i = 0; i < out.size(); ++i)
    if (vote.outcome[i] == VoteOutcome::kUnambiguous && !vote.split[i])
      out[i] = vote.labels[i];
  return out;
}

}  // namespace mkpose
