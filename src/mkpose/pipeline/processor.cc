#include "mkpose/pipeline/processor.h"

#include <map>
#include <opencv2/core.hpp>
#include <optional>

#include "mkpose/cloud/blobs.h"
#include "mkpose/cloud/cluster.h"
#include "mkpose/cloud/foreground.h"
#include "mkpose/cloud/point_cloud.h"
#include "mkpose/cloud/voxel.h"
#include "mkpose/geodesic/graph.h"
#include "mkpose/io/kinect.h"
#include "mkpose/mvs/flow.h"
#include "mkpose/mvs/label.h"
#include "mkpose/mvs/mvs.h"
#include "mkpose/mvs/refine.h"
#include "mkpose/mvs/vote.h"
#include "mkpose/skeleton/posture_tracker.h"
#include "mkpose/util/error.h"
#include "mkpose/util/parallel.h"
#include "mkpose/util/timer.h"

namespace mkpose {

struct PipelineOptionsImpl {
  ForegroundOptions foreground;  // the background models and the registration
  VoxelGridOptions voxel;
  ClusterOptions cluster;
  BlobTrackerOptions blobs;
  GraphOptions graph;
  PostureTrackerOptions posture;
  MvsOptions mvs;
};

PipelineOptions::PipelineOptions() : impl_(std::make_unique<PipelineOptionsImpl>()) { Bind(); }
PipelineOptions::PipelineOptions(const PipelineOptions& other)
    : until(other.until),
      threads(other.threads),
      impl_(std::make_unique<PipelineOptionsImpl>(*other.impl_)) {
  Bind();
}
PipelineOptions& PipelineOptions::operator=(const PipelineOptions& other) {
  if (this != &other) {
    *impl_ = *other.impl_;
    until = other.until;
    threads = other.threads;
  }
  return *this;
}
PipelineOptions::~PipelineOptions() = default;
bool PipelineOptions::mvs_enabled() const { return impl_->mvs.enabled; }
bool PipelineOptions::mvs_needs_truth_labels() const {
  const std::string& source = impl_->mvs.label.previous_source;
  return impl_->mvs.enabled && source != "posture" && source != "truth_skeleton";
}
bool PipelineOptions::mvs_needs_truth_skeleton() const {
  return impl_->mvs.enabled && impl_->mvs.label.previous_source == "truth_skeleton";
}

const std::string& PipelineOptions::mvs_previous_source() const {
  return impl_->mvs.label.previous_source;
}

void PipelineOptions::Bind() {
  registry_ = std::make_unique<OptionRegistry>();
  OptionRegistry* r = registry_.get();
  PipelineOptionsImpl* o = impl_.get();
  o->foreground.Register(r, "cloud.foreground");
  o->voxel.Register(r, "cloud.voxel");
  o->cluster.Register(r, "cloud.cluster");
  o->blobs.Register(r, "cloud.blobs");
  r->Add("geodesic.graph.search_radius_m", &o->graph.search_radius_m,
         "sec. 2: 3D search radius of the geodesic graph, m");
  r->Add("geodesic.graph.max_neighbours", &o->graph.max_neighbours,
         "cap on graph neighbours per vertex (0 none)");
  o->posture.Register(r, "posture.");
  o->mvs.Register(r, "mvs");
  r->AddCheck([o](std::string* why) { return o->foreground.Check(why); });
  r->AddCheck([o](std::string* why) { return o->voxel.Check(why); });
  r->AddCheck([o](std::string* why) { return o->cluster.Check(why); });
  r->AddCheck([o](std::string* why) { return o->blobs.Check(why); });
  r->AddCheck([o](std::string* why) { return o->graph.Check(why); });
  r->AddCheck([o](std::string* why) { return o->posture.Check(why); });
  r->AddCheck([o](std::string* why) { return o->mvs.Check(why); });
}

namespace {

// What the results keep of a comparison with the truth labels.
LabelTruth ToLabelTruth(const BlobLabelAgreement& a) {
  LabelTruth t;
  t.known = a.total.known;
  t.correct = a.total.correct;
  t.contact_points = a.contact_points;
  t.contact_correct = a.contact_correct;
  t.contact_incompatible = a.contact_incompatible;
  return t;
}

SegmentTruth ToSegmentTruth(const BlobLabelAgreement& a) {
  SegmentTruth t;
  t.known = a.known_by_segment;
  t.labelled = a.labelled_by_segment;
  t.correct = a.correct_by_segment;
  t.offset_m = a.offset_by_segment_m;
  return t;
}

enum UntilStage { kUntilDecode, kUntilBackground, kUntilForeground, kUntilVoxel,
                  kUntilCluster, kUntilBlobs, kUntilPosture, kUntilAll };

UntilStage ParseUntil(const std::string& s) {
  static const char* kNames[] = {"decode", "background", "foreground", "voxel",
                                 "cluster", "blobs", "posture", "all"};
  for (int i = 0; i <= kUntilAll; ++i)
    if (s == kNames[i]) return static_cast<UntilStage>(i);
  throw OptionError("until = '" + s + "' is not a stage");
}

std::string StatusString(PostureStatus s) {
  switch (s) {
    case PostureStatus::kNotInitialised: return "not_initialised";
    case PostureStatus::kInitialised: return "initialised";
    case PostureStatus::kTracked: return "tracked";
    case PostureStatus::kFitFailed: return "fit_failed";
    case PostureStatus::kLostLandmarks:
    case PostureStatus::kNoPoints: return "lost";
  }
  return "lost";
}

std::vector<std::pair<int, int>> EdgeList(const Graph& g) {
  std::vector<std::pair<int, int>> out;
  for (int v = 0; v < g.num_vertices; ++v)
    for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k)
      if (v < g.targets[k]) out.emplace_back(v, g.targets[k]);
  return out;
}

}  // namespace

struct FrameProcessor::Impl {
  SequenceInfo info;
  std::vector<KinectCalibration> calibrations;
  PipelineOptions options;
  const PipelineOptionsImpl& o;
  UntilStage until;
  bool mvs_on;

  std::vector<DepthLut> luts;
  MultiViewForeground foreground;
  std::vector<FlowChain> flows;
  // The stateless stages, one instance per thread that may run them (their
  // scratch buffers): Finish's, and PrepareAhead's.
  VoxelGrid voxel, voxel_ahead;
  EuclideanClusterer clusterer, clusterer_ahead;
  BlobTracker blob_tracker;
  MultiViewVoter voter;
  std::map<int, PostureTracker> trackers;  // by blob track id

  // The feedback loop's memory per track: the previous blob and its posture.
  struct Previous {
    int64_t frame = -1;
    std::vector<Eigen::Vector3f> points;
    std::vector<int> views;
    std::vector<Capsule> capsules;
    // What the MVS labelled these points when they were the current blob
    // (empty: no vote then); mvs.label.previous_votes.
    std::vector<int> mvs_labels;
    // The MVS's projections of these points into each camera then (empty: no
    // vote), reused by the next vote: the same points in the same cameras.
    std::vector<CameraProjections> projections;
    // Their truth labels and self-contact points (sequences with truth
    // labels): the labels given to these points are scored against them.
    std::vector<int> truth;
    std::vector<uint8_t> contact;
    // Where the track's hands were in the last votes (mvs.hands).
    HandHistory hands;
    // The truth joints of the track's subject then (SetTruthSkeleton).
    std::optional<std::array<Eigen::Vector3d, kNumJoints>> truth_skeleton;
  };
  std::map<int, Previous> previous;
  std::vector<ImageF> previous_depth;  // per view, for the voter's visibility test

  explicit Impl(const SequenceInfo& i, std::vector<KinectCalibration> c, const PipelineOptions& opt)
      : info(i),
        calibrations(std::move(c)),
        options(opt),
        o(options.impl()),
        until(ParseUntil(opt.until)),
        mvs_on(o.mvs.enabled && !i.foreground_only),
        foreground(o.foreground, calibrations),
        voxel(o.voxel),
        voxel_ahead(o.voxel),
        clusterer(o.cluster),
        clusterer_ahead(o.cluster),
        blob_tracker(o.blobs),
        voter(o.mvs.vote) {
    options.registry().CheckAll();
    for (const auto& cal : calibrations) {
      luts.emplace_back(cal.depth);
      if (mvs_on) flows.emplace_back(o.mvs.flow);
    }
    previous_depth.resize(calibrations.size());
  }

  // The voxel grid, the clustering and each cluster's features (no state
  // across frame sets, so PrepareAhead or Finish runs them, whichever comes
  // first); false when --until stops there.
  bool Downsample(VoxelGrid* grid, EuclideanClusterer* clusters_of, const Cloud& cloud,
                  Cloud* down, Clusters* clusters, std::vector<BlobFeatures>* features,
                  FrameOutput* out);
  // Downsample() of a prepared frame set, the first time it is asked for
  // (PrepareAhead's or Finish's instances, whichever thread comes first).
  void DownsampleOnce(PreparedFrame* p, VoxelGrid* grid, EuclideanClusterer* clusters_of);
  // Optical flow of every view (sec. 2.1), pushed every frame set so that the
  // chain from the previous posture's frame to this one exists. In Finish,
  // on the thread that votes: the chains advance in frame-set order there,
  // and the preparing thread, which reads and decodes, is the busier one.
  void PushFlows(PreparedFrame* p, int threads, FrameOutput* out);
  // From the blob tracker on: shared by raw and foreground-only sequences.
  void ProcessBlobs(const Cloud& down, const Clusters& clusters,
                    const std::vector<BlobFeatures>& features, const FrameSet* set,
                    const std::vector<ImageF>* depths, const std::vector<FlowChain>* flow_chains,
                    bool keep, FrameOutput* out);
};

FrameProcessor::FrameProcessor(const SequenceInfo& info,
                               std::vector<KinectCalibration> calibrations,
                               const PipelineOptions& options)
    : impl_(std::make_unique<Impl>(info, std::move(calibrations), options)) {}

FrameProcessor::~FrameProcessor() = default;

struct PreparedFrame {
  FrameSet set;
  FrameOutput out;  // counts and the per-view stages' times so far
  std::vector<ImageF> depths;
  Cloud cloud;
  Cloud down;  // the voxel grid's cloud, its clusters and their features
  Clusters clusters;
  std::vector<BlobFeatures> features;
  bool downsampled = false;      // down and clusters are made (PrepareAhead)
  std::vector<ImageU8> greys;   // per view, for the flow (empty: no colour)
  bool stopped = false;          // --until stopped before the blob tracker
  double prepare_ms = 0;
};

void PreparedFrameDeleter::operator()(PreparedFrame* p) const { delete p; }

const FrameSet& FrameProcessor::SetOf(const PreparedFrame& prepared) { return prepared.set; }

FrameOutput FrameProcessor::Process(const FrameSet& set, bool keep_details) {
  PreparedFramePtr p = Prepare(set);
  return Finish(*p, keep_details);
}

PreparedFramePtr FrameProcessor::Prepare(FrameSet set, int threads) {
  Impl& m = *impl_;
  if (threads <= 0) threads = m.options.threads;
  // OpenCV's own thread pool would make --threads 1 use every core; the
  // processor parallelises over views itself.
  cv::setNumThreads(1);
  PreparedFramePtr p(new PreparedFrame());
  p->set = std::move(set);
  const FrameSet& fs = p->set;
  FrameOutput& out = p->out;
  out.frame_set = fs.index;
  out.host_time = fs.host_time;
  out.time_spread_s = fs.time_spread_s;
  Stopwatch total;
  const int num_views = static_cast<int>(std::min(fs.views.size(), m.calibrations.size()));
  p->depths.resize(num_views);
  std::vector<ImageF>& depths = p->depths;
  p->greys.resize(num_views);
  std::vector<ImageU8>& greys = p->greys;
  for (int k = 0; k < num_views; ++k) out.views += fs.views[k].has_depth ? 1 : 0;
  auto finish = [&]() {
    p->stopped = true;
    p->prepare_ms = total.ElapsedMs();
    return std::move(p);
  };

  Stopwatch clock;
  ParallelFor(num_views, threads, [&](int k) {
    const KinectFrame& view = fs.views[k];
    if (view.has_depth) depths[k] = DecodeDepth(view.raw_depth, m.luts[k]);
    if (m.mvs_on && view.has_color) {
      greys[k] = view.color.channels == 1 ? RgbToGray(DemosaicGrbg(view.color))
                                          : RgbToGray(view.color);
    }
  });
  out.stage_ms[kStageDecode] = clock.ElapsedMs();
  if (m.until == kUntilDecode) return finish();

  // Background models, masks and registration of every view at once: the
  // views seed each other (MultiViewForeground), so the two stages are one
  // call, timed as the background stage.
  // (--until background therefore stops after the registration too.)
  clock.Restart();
  std::vector<const ImageF*> depth_ptrs(m.calibrations.size(), nullptr);
  for (int k = 0; k < num_views; ++k)
    if (!depths[k].empty()) depth_ptrs[k] = &depths[k];
  m.foreground.Process(depth_ptrs, &p->cloud);
  out.foreground_points = static_cast<int64_t>(p->cloud.size());
  out.stage_ms[kStageBackground] = clock.ElapsedMs();
  if (m.until == kUntilBackground || m.until == kUntilForeground) return finish();

  p->prepare_ms = total.ElapsedMs();
  return p;
}

void FrameProcessor::PrepareAhead(PreparedFrame& prepared) {
  Stopwatch total;
  impl_->DownsampleOnce(&prepared, &impl_->voxel_ahead, &impl_->clusterer_ahead);
  prepared.prepare_ms += total.ElapsedMs();
}

void FrameProcessor::Impl::DownsampleOnce(PreparedFrame* p, VoxelGrid* grid,
                                          EuclideanClusterer* clusters_of) {
  if (p->stopped || p->downsampled) return;
  p->downsampled = true;
  if (!Downsample(grid, clusters_of, p->cloud, &p->down, &p->clusters, &p->features, &p->out))
    p->stopped = true;
}

FrameOutput FrameProcessor::Finish(PreparedFrame& prepared, bool keep_details) {
  Impl& m = *impl_;
  PreparedFrame* p = &prepared;
  Stopwatch total;
  m.DownsampleOnce(p, &m.voxel, &m.clusterer);
  FrameOutput out = std::move(p->out);
  if (!p->stopped) {
    if (m.mvs_on && m.until == kUntilAll)
      m.PushFlows(p, std::max(1, m.options.threads - 1), &out);
    m.ProcessBlobs(p->down, p->clusters, p->features, &p->set, &p->depths, &m.flows,
                   keep_details, &out);
    if (m.mvs_on) {
      for (size_t k = 0; k < p->depths.size(); ++k)
        if (!p->depths[k].empty()) m.previous_depth[k] = std::move(p->depths[k]);
    }
  }
  out.total_ms = p->prepare_ms + total.ElapsedMs();
  return out;
}

void FrameProcessor::SetTruthSkeleton(
    int track, const std::array<Eigen::Vector3d, kNumJoints>& joints) {
  auto it = impl_->previous.find(track);
  if (it == impl_->previous.end()) return;  // no MVS state for it: nothing to label
  it->second.truth_skeleton = joints;
}

FrameOutput FrameProcessor::ProcessForeground(int index, double host_time,
                                              const ForegroundCloud& fg, bool keep_details) {
  Impl& m = *impl_;
  cv::setNumThreads(1);
  FrameOutput out;
  out.frame_set = index;
  out.host_time = host_time;
  Stopwatch total;
  Cloud cloud;
  cloud.reserve(fg.xyz.size());
  int max_view = -1;
  for (size_t i = 0; i < fg.xyz.size(); ++i) {
    const uint8_t v = i < fg.view.size() ? fg.view[i] : 0;
    max_view = std::max<int>(max_view, v);
    cloud.push_back(fg.xyz[i], v, -1);
  }
  out.views = max_view + 1;
  out.foreground_points = static_cast<int64_t>(cloud.size());
  if (m.until <= kUntilForeground) {
    out.total_ms = total.ElapsedMs();
    return out;
  }
  Cloud down;
  Clusters clusters;
  std::vector<BlobFeatures> features;
  if (m.Downsample(&m.voxel, &m.clusterer, cloud, &down, &clusters, &features, &out))
    m.ProcessBlobs(down, clusters, features, nullptr, nullptr, nullptr, keep_details, &out);
  out.total_ms = total.ElapsedMs();
  return out;
}

void FrameProcessor::Impl::PushFlows(PreparedFrame* p, int threads, FrameOutput* out) {
  Stopwatch clock;
  std::vector<FlowChain*> chains;
  std::vector<const ImageU8*> grey_ptrs;
  std::vector<PixelRect> rois;
  // Where this frame set's foreground (every view's) projects into each RGB
  // camera: the previous blob's points are moved from there (mvs.flow.roi).
  // ~4000 points bound it well; the chain's margin covers what they miss.
  const int stride = std::max<int>(1, static_cast<int>(p->cloud.size() / 4000));
  for (size_t k = 0; k < p->greys.size() && k < flows.size(); ++k) {
    if (p->greys[k].empty()) continue;
    chains.push_back(&flows[k]);
    grey_ptrs.push_back(&p->greys[k]);
    rois.push_back(ProjectedBounds(p->cloud.xyz, calibrations[k].rgb,
                                   calibrations[k].rgb_from_world, stride));
  }
  PushAll(chains, p->set.index, grey_ptrs, threads, rois);
  out->stage_ms[kStageFlow] = clock.ElapsedMs();
}

bool FrameProcessor::Impl::Downsample(VoxelGrid* grid, EuclideanClusterer* clusters_of,
                                      const Cloud& cloud, Cloud* down, Clusters* clusters,
                                      std::vector<BlobFeatures>* features, FrameOutput* out) {
  Stopwatch clock;
  grid->Filter(cloud, down);
  out->cloud_points = static_cast<int64_t>(down->size());
  out->stage_ms[kStageVoxel] = clock.ElapsedMs();
  if (until == kUntilVoxel) return false;

  clock.Restart();
  clusters_of->Extract(down->xyz, clusters);
  out->clusters = static_cast<int>(clusters->size());
  out->stage_ms[kStageCluster] = clock.ElapsedMs();
  if (until == kUntilCluster) return false;
  // The blob stage's share that needs this frame set only (the hull is most of it).
  clock.Restart();
  features->clear();
  for (const auto& c : *clusters) features->push_back(ComputeBlobFeatures(down->xyz, c, true));
  out->stage_ms[kStageBlobs] += clock.ElapsedMs();
  return true;
}

void FrameProcessor::Impl::ProcessBlobs(const Cloud& down, const Clusters& clusters,
                                        const std::vector<BlobFeatures>& features,
                                        const FrameSet* set,
                                        const std::vector<ImageF>* depths,
                                        const std::vector<FlowChain>* flow_chains, bool keep,
                                        FrameOutput* out) {
  Stopwatch clock;
  const std::vector<TrackedBlob>& blobs = blob_tracker.Update(down.xyz, clusters, &features);
  // One posture per human track; a merged blob (people in contact) is split
  // into its tracks' parts.
  struct Part {
    int track;
    const std::vector<int>* indices;
  };
  std::vector<Part> parts;
  for (const TrackedBlob& b : blobs) {
    if (!b.human) continue;
    if (b.parts.empty()) {
      parts.push_back({b.track_id, &b.indices});
    } else {
      std::vector<int> ids{b.track_id};
      ids.insert(ids.end(), b.merged_with.begin(), b.merged_with.end());
      for (size_t p = 0; p < b.parts.size() && p < ids.size(); ++p)
        parts.push_back({ids[p], &b.parts[p]});
    }
  }
  std::sort(parts.begin(), parts.end(),
            [](const Part& a, const Part& b) { return a.track < b.track; });
  out->humans = static_cast<int>(parts.size());
  out->stage_ms[kStageBlobs] += clock.ElapsedMs();
  if (until == kUntilBlobs) return;

  // Trackers of tracks that are gone are forgotten.
  for (auto it = trackers.begin(); it != trackers.end();) {
    bool alive = false;
    for (const TrackState& t : blob_tracker.tracks()) alive = alive || t.id == it->first;
    if (!alive) {
      previous.erase(it->first);
      it = trackers.erase(it);
    } else {
      ++it;
    }
  }

  std::vector<VoteCamera> cameras;
  if (mvs_on && until == kUntilAll && set != nullptr && flow_chains != nullptr) {
    for (size_t k = 0; k < calibrations.size() && k < flow_chains->size(); ++k) {
      VoteCamera c;
      c.rgb = calibrations[k].rgb;
      c.rgb_from_world = calibrations[k].rgb_from_world;
      c.flow = &(*flow_chains)[k];
      c.ir = calibrations[k].ir;
      c.ir_from_world = calibrations[k].rgb_from_ir.inverse() * calibrations[k].rgb_from_world;
      c.depth_current = depths && !(*depths)[k].empty() ? &(*depths)[k] : nullptr;
      c.depth_previous = previous_depth[k].empty() ? nullptr : &previous_depth[k];
      cameras.push_back(c);
    }
  }

  bool has_truth_labels = false;
  if (set != nullptr)
    for (const auto& v : set->views) has_truth_labels = has_truth_labels || !v.truth_labels.empty();
  for (const Part& part : parts) {
    SubjectOutput so;
    so.track = part.track;
    const std::vector<int>& idx = *part.indices;
    std::vector<Eigen::Vector3f> points(idx.size());
    std::vector<int> views(idx.size());
    for (size_t i = 0; i < idx.size(); ++i) {
      points[i] = down.xyz[idx[i]];
      views[i] = down.view[idx[i]];
    }
    so.blob_points = static_cast<int>(points.size());
    // Truth labels of the blob's points, where the sequence has them.
    std::vector<int> truth;
    if (has_truth_labels) {
      truth.assign(idx.size(), 0);
      for (size_t i = 0; i < idx.size(); ++i) {
        const int view = down.view[idx[i]], px = down.pixel[idx[i]];
        if (view < static_cast<int>(set->views.size()) && px >= 0 &&
            !set->views[view].truth_labels.empty())
          truth[i] = set->views[view].truth_labels.data[px];
      }
    }

    clock.Restart();
    const Graph naive = BuildNaiveGraph(points, o.graph);
    out->stage_ms[kStageGraph] += clock.ElapsedMs();
    so.naive_edges = naive.num_edges();
    const Graph* graph = &naive;
    Graph refined;
    std::vector<int> mvs_labels;
    // What the next frame set's labelling carries of this vote
    // (mvs.label.carried_votes): every label, or the confident ones.
    const bool carry_confident = o.mvs.label.carried_votes == "confident";
    std::vector<int> carried;
    std::vector<CameraProjections> projections;
    Previous& prev = previous[part.track];
    // The blob's self-contact points, where its labels are scored now and, as
    // the previous blob, in the next frame set.
    std::vector<uint8_t> contact;
    if (!cameras.empty() && !truth.empty()) contact = ContactVertices(naive, truth);
    if (!cameras.empty()) {
      // sec. 2.1: label the previous blob with the previous posture, vote on
      // the current blob through the flow chains, then sec. 2.2's refined graph.
      if (prev.frame >= 0 && !prev.capsules.empty()) {
        clock.Restart();
        const std::string& source = o.mvs.label.previous_source;
        std::vector<SubjectCapsules> posture{{0, prev.capsules}};
        if (source == "truth_skeleton") {
          if (!prev.truth_skeleton)
            throw OptionError(
                "mvs.label.previous_source = truth_skeleton: frame set " +
                std::to_string(set->index) + " follows one whose track " +
                std::to_string(part.track) +
                " has no truth skeleton (no truth/joints.csv frame at that time, a "
                "joint not visible there, or no subject matched to the track)");
          // A previous posture means a tracker: the capsules take its radii.
          // Displaced first, as mvs.label.skeleton_offset_m / _jitter_m say.
          const auto on_truth = CapsulesFromJoints(
              PerturbSkeleton(*prev.truth_skeleton, o.mvs.label, part.track, prev.frame),
              trackers.at(part.track).dimensions().radius);
          posture[0].capsules.assign(on_truth.begin(), on_truth.end());
        }
        LengthenHands(o.mvs.label.hand_tip_extension_m, &posture);
        if (options.mvs_needs_truth_labels() && prev.truth.size() != prev.points.size())
          throw OptionError("mvs.label.previous_source = " + source + ": frame set " +
                            std::to_string(set->index) +
                            " follows one without truth label images");
        std::vector<int> prev_labels =
            source == "truth" ? prev.truth
                              : LabelPreviousPoints(prev.points, posture, o.mvs.label,
                                                    nullptr, prev.mvs_labels);
        if (source == "truth_at_contacts" || source == "truth_outside_contacts")
          prev_labels =
              SubstituteTruthLabels(std::move(prev_labels), prev.truth, prev.contact,
                                    source == "truth_at_contacts");
        out->stage_ms[kStageLabel] += clock.ElapsedMs();
        if (prev.truth.size() == prev.points.size() && !prev.truth.empty()) {
          const BlobLabelAgreement a =
              CompareBlobLabels(prev_labels, prev.truth, prev.contact, &prev.points);
          so.previous_truth = ToLabelTruth(a);
          so.previous_segments = ToSegmentTruth(a);
        }
        clock.Restart();
        voter.SetPrevious(cameras, prev.frame, set->index, prev.points, prev_labels, prev.views,
                          posture, &prev.projections);
        VoteResult vote = voter.Vote(points, views);
        SeparateHands(points, prev.hands, set->index, o.mvs.hands, &vote.labels);
        RecordHands(points, vote.labels, set->index, o.mvs.hands, &prev.hands);
        projections = std::move(vote.projections);
        out->stage_ms[kStageVote] += clock.ElapsedMs();
        clock.Restart();
        RefineStats stats;
        refined = RefineGraph(naive, vote.labels, o.mvs.refine, &stats);
        out->stage_ms[kStageRefine] += clock.ElapsedMs();
        graph = &refined;
        if (carry_confident) carried = ConfidentLabels(vote);
        mvs_labels = std::move(vote.labels);
        so.refined_edges = stats.refined_edges;
        so.rejected_a = stats.rejected_a;
        so.rejected_b = stats.rejected_b;
        so.rejected_c = stats.rejected_c;
        so.contact_removed = stats.contact_removed;
        so.label_points = vote.stats.points;
        so.unambiguous = vote.stats.unambiguous;
        so.tie = vote.stats.tie;
        so.fallback_3d = vote.stats.fallback_3d;
        so.unlabelled = vote.stats.unlabelled;
        if (!truth.empty()) {
          const BlobLabelAgreement a =
              CompareBlobLabels(mvs_labels, truth, contact, &points);
          so.vote_truth = ToLabelTruth(a);
          so.vote_segments = ToSegmentTruth(a);
        }
        if (!truth.empty() && so.previous_truth.scored()) {
          const VoteErrorSources e =
              AttributeVoteErrors(vote.camera_votes, vote.camera_sources,
                                  vote.stats.cameras.size(), truth, prev.truth);
          so.vote_sources = {e.votes, e.incompatible, e.inherited, e.spilled};
        }
        if (keep) so.camera_votes = std::move(vote.camera_votes);
      } else {
        // No previous posture yet: the refined graph is the naive one.
        so.refined_edges = so.naive_edges;
        so.rejected_a = so.rejected_b = so.rejected_c = so.contact_removed = 0;
      }
      if (!truth.empty()) {
        const EdgeValidity vn = CountEdgeValidity(naive, truth);
        const EdgeValidity vr = CountEdgeValidity(*graph, truth);
        so.invalid_naive = vn.invalid;
        so.valid_naive = vn.valid;
        so.invalid_refined = vr.invalid;
        so.valid_refined = vr.valid;
        so.invalid_naive_by_contact = vn.invalid_by_contact;
        so.invalid_refined_by_contact = vr.invalid_by_contact;
      }
    }

    auto it = trackers.find(part.track);
    if (it == trackers.end()) it = trackers.emplace(part.track, PostureTracker(o.posture)).first;
    const PostureEstimate est =
        it->second.Update(points, *graph, mvs_labels.empty() ? nullptr : &mvs_labels);
    out->stage_ms[kStageAgex] += est.agex_ms;
    out->stage_ms[kStageLandmarks] += est.landmarks_ms;
    out->stage_ms[kStageFit] += est.fit_ms;
    so.status = StatusString(est.status);
    so.has_posture = est.has_posture;
    so.joints = est.joints;
    so.fit_iterations = est.fit.iterations;
    so.fit_cost = est.fit.final_cost;
    if (est.has_posture) so.capsules.assign(est.capsules.begin(), est.capsules.end());
    static_assert(kRecordPrimaries == kNumPrimary && kRecordSecondaries == kNumSecondary);
    // The tracker sought landmarks unless it has seen no T-pose yet or had no
    // points (whatever came of the fit afterwards).
    const bool sought = est.status != PostureStatus::kNotInitialised &&
                        est.status != PostureStatus::kNoPoints;
    for (int p = 0; p < kNumPrimary; ++p) {
      const int v = est.primary_vertex[p];
      so.landmark_state[p] = !sought  ? LandmarkState::kNotSought
                             : v >= 0 ? LandmarkState::kUsed
                                      : LandmarkState::kNone;
      if (v >= 0 && static_cast<size_t>(v) < truth.size())
        so.primary_truth_label[p] = truth[v];
    }
    so.hand_on_axis = est.hand_on_axis;
    for (int k = 0; k < kNumSecondary; ++k) {
      so.landmark_state[kNumPrimary + k] =
          !sought                        ? LandmarkState::kNotSought
          : est.secondary_vertex[k] >= 0 ? LandmarkState::kUsed
          : est.gated_vertex[k] >= 0     ? LandmarkState::kGated
                                         : LandmarkState::kNone;
      so.secondary_position[k] = est.secondary_position[k];
    }

    // The feedback loop: this blob and posture label the next frame set's.
    if (mvs_on && set != nullptr) {
      prev.frame = set->index;
      prev.points = points;
      prev.views = views;
      prev.capsules = so.capsules;
      prev.mvs_labels = carry_confident ? std::move(carried) : mvs_labels;
      prev.projections = std::move(projections);
      prev.truth = truth;
      prev.contact = std::move(contact);
      prev.truth_skeleton.reset();  // SetTruthSkeleton's, after this frame set
    }
    if (keep) {
      so.points = points;
      so.truth_labels = truth;
      so.mvs_labels = mvs_labels;
      so.naive_edge_list = EdgeList(naive);
      if (graph != &naive) so.refined_edge_list = EdgeList(*graph);
      so.estimate = est;
    }
    out->subjects.push_back(std::move(so));
  }
  // The chains themselves are bounded by mvs.flow.max_chain_frames.
}

}  // namespace mkpose
