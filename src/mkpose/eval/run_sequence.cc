#include "mkpose/eval/run_sequence.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include "mkpose/eval/metrics.h"
#include "mkpose/eval/results_writer.h"
#include "mkpose/io/kinect.h"
#include "mkpose/io/pcd.h"
#include "mkpose/io/png.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/vicon.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/file.h"
#include "mkpose/util/interrupt.h"
#include "mkpose/util/log.h"
#include "mkpose/util/timer.h"

namespace mkpose {

namespace fs = std::filesystem;

void RunOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + "view_frame_set", &view_frame_set,
         "frame set dumped to views/ for the figures: the first with a posture from this "
         "one on "
         "(-2 auto: from the middle of the sequence on, -1 none)");
  r->Add(prefix + "max_frame_sets", &max_frame_sets, "process at most this many frame sets (0 all)");
}

bool RunOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(view_frame_set, -2);
  MKPOSE_CHECK_OPTION_GE(max_frame_sets, 0);
  return true;
}

namespace {

// Counts a recording's depth frames from its INDEX.txt (for progress only).
int64_t CountDepthFrames(const fs::path& index) {
  std::ifstream in(index);
  int64_t n = 0;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("d-", 0) == 0) ++n;
  return n;
}

std::string F6(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  return buf;
}

// views/: the blob, both graphs and the skeletons of one frame set (Figs. 2, 4).
void WriteViews(const fs::path& dir, const FrameOutput& out, const FrameSet* set,
                const std::vector<KinectCalibration>& calibrations,
                const std::vector<std::string>& subject_names,
                const std::vector<int>& subject_of, const SkeletonSample* vicon,
                double time_s) {
  fs::create_directories(dir);
  std::ofstream points = OpenOut(dir / "points.csv"),
                naive = OpenOut(dir / "naive_edges.csv"),
                refined = OpenOut(dir / "refined_edges.csv"),
                skeleton = OpenOut(dir / "skeleton.csv"),
                landmarks = OpenOut(dir / "landmarks.csv"),
                votes = OpenOut(dir / "votes.csv");
  points << "subject,index,x,y,z,truth_label,mvs_label\n";
  naive << "subject,i,j,invalid\n";
  refined << "subject,i,j,invalid\n";
  skeleton << "subject,joint,x,y,z,vicon_x,vicon_y,vicon_z\n";
  landmarks << "subject,kind,name,vertex,x,y,z\n";
  votes << "subject,index";
  for (size_t k = 0; k < calibrations.size(); ++k) votes << ",k" << k;
  votes << '\n';
  for (size_t s = 0; s < out.subjects.size(); ++s) {
    const SubjectOutput& so = out.subjects[s];
    const std::string name = subject_of[s] >= 0 ? subject_names[subject_of[s]]
                                                : "track" + std::to_string(so.track);
    for (size_t i = 0; i < so.points.size(); ++i) {
      points << name << ',' << i << ',' << F6(so.points[i].x()) << ',' << F6(so.points[i].y())
             << ',' << F6(so.points[i].z()) << ','
             << (i < so.truth_labels.size() ? std::to_string(so.truth_labels[i]) : "") << ','
             << (i < so.mvs_labels.size() ? std::to_string(so.mvs_labels[i]) : "") << '\n';
    }
    auto edges = [&](std::ofstream& f, const std::vector<std::pair<int, int>>& list) {
      for (const auto& [i, j] : list) {
        f << name << ',' << i << ',' << j << ',';
        if (!so.truth_labels.empty())
          f << (EdgeInvalid(so.truth_labels[i], so.truth_labels[j]) ? 1 : 0);
        f << '\n';
      }
    };
    const size_t cameras = calibrations.size();
    if (cameras > 0 && so.camera_votes.size() == so.points.size() * cameras)
      for (size_t i = 0; i < so.points.size(); ++i) {
        votes << name << ',' << i;
        for (size_t k = 0; k < cameras; ++k) votes << ',' << so.camera_votes[i * cameras + k];
        votes << '\n';
      }
    edges(naive, so.naive_edge_list);
    edges(refined, so.refined_edge_list);
    auto landmark = [&](const char* kind, const std::string& what, int vertex,
                        const Eigen::Vector3f& p) {
      landmarks << name << ',' << kind << ',' << what << ',' << vertex << ',' << F6(p.x())
                << ',' << F6(p.y()) << ',' << F6(p.z()) << '\n';
    };
    const PostureEstimate& est = so.estimate;
    for (size_t e = 0; e < est.extrema.size(); ++e)
      landmark("extremum", std::to_string(e + 1), est.extrema[e], so.points[est.extrema[e]]);
    for (int l = 0; l < kNumPrimary; ++l)
      if (est.primary_vertex[l] >= 0)
        landmark("primary", PrimaryName(l), est.primary_vertex[l], est.primary_position[l]);
    // A secondary landmark's position is its ring's centroid, the vertex the
    // ring point nearest it.
    for (int l = 0; l < kNumSecondary; ++l)
      if (est.secondary_vertex[l] >= 0)
        landmark("secondary", SecondaryName(l), est.secondary_vertex[l],
                 est.secondary_position[l]);
    // The rings the tracking gate dropped (landmarks.csv's "gated"): where a
    // ring slid to, though the fit did not get it.
    for (int l = 0; l < kNumSecondary; ++l)
      if (est.gated_vertex[l] >= 0)
        landmark("gated", SecondaryName(l), est.gated_vertex[l],
                 est.secondary_position[l]);
    if (!so.has_posture) continue;
    for (int j = 0; j < kNumJoints; ++j) {
      skeleton << name << ',' << JointName(j) << ',' << F6(so.joints[j].x()) << ','
               << F6(so.joints[j].y()) << ',' << F6(so.joints[j].z());
      if (vicon && subject_of[s] >= 0 && vicon->visible[subject_of[s]][j]) {
        const Eigen::Vector3d& p = vicon->position[subject_of[s]][j];
        skeleton << ',' << F6(p.x()) << ',' << F6(p.y()) << ',' << F6(p.z());
      } else {
        skeleton << ",,,";
      }
      skeleton << '\n';
    }
  }
  if (set != nullptr) {
    for (size_t k = 0; k < calibrations.size() && k < set->views.size(); ++k) {
      const KinectFrame& view = set->views[k];
      if (!view.has_color) continue;
      const ImageU8 rgb =
          view.color.channels == 1 ? DemosaicGrbg(view.color) : view.color;
      WritePng(dir / ("color_k" + std::to_string(k) + ".png"), rgb);
      const fs::path overlay_csv = dir / ("overlay_k" + std::to_string(k) + ".csv");
      std::ofstream overlay = OpenOut(overlay_csv);
      overlay << "subject,joint,u,v,vicon_u,vicon_v\n";
      for (size_t s = 0; s < out.subjects.size(); ++s) {
        const SubjectOutput& so = out.subjects[s];
        if (!so.has_posture) continue;
        const std::string name = subject_of[s] >= 0 ? subject_names[subject_of[s]]
                                                    : "track" + std::to_string(so.track);
        for (int j = 0; j < kNumJoints; ++j) {
          const Eigen::Vector2d uv = ProjectToRgb(calibrations[k], so.joints[j]);
          overlay << name << ',' << JointName(j) << ',' << F6(uv.x()) << ',' << F6(uv.y());
          if (vicon && subject_of[s] >= 0 && vicon->visible[subject_of[s]][j]) {
            const Eigen::Vector2d vv = ProjectToRgb(calibrations[k], vicon->position[subject_of[s]][j]);
            overlay << ',' << F6(vv.x()) << ',' << F6(vv.y());
          } else {
            overlay << ",,";
          }
          overlay << '\n';
        }
      }
      CloseChecked(overlay, overlay_csv);
    }
  }
  CloseChecked(points, dir / "points.csv");
  CloseChecked(naive, dir / "naive_edges.csv");
  CloseChecked(refined, dir / "refined_edges.csv");
  CloseChecked(skeleton, dir / "skeleton.csv");
  CloseChecked(landmarks, dir / "landmarks.csv");
  CloseChecked(votes, dir / "votes.csv");
  WriteText(dir / "frame.json", "{\"frame_set\": " + std::to_string(out.frame_set) +
                                    ", \"time_s\": " + F6(time_s) + "}\n");
}

// Reads and prepares frame sets (decode, background, foreground; the voxel
// grid and clustering too when the consumer is busy) on a thread of its own, a
// bounded queue ahead of the consumer, so that frame set N+1's per-view stages
// overlap frame set N's flow, posture and voting on two cores. The
// results are those of the plain loop: each half runs its frame sets in order.
class PreparedQueue {
 public:
  PreparedQueue(FrameSetReader* reader, FrameProcessor* processor, int64_t max_sets,
                int prepare_threads, size_t capacity = 2)
      : reader_(reader), processor_(processor), max_sets_(max_sets),
        prepare_threads_(prepare_threads), capacity_(capacity),
        thread_([this] { Produce(); }) {}
  ~PreparedQueue() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  // Null at the end; rethrows the producer's error.
  PreparedFramePtr Pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !queue_.empty() || done_; });
    if (!queue_.empty()) {
      auto p = std::move(queue_.front());
      queue_.pop_front();
      changed_.notify_all();
      return p;
    }
    if (error_) std::rethrow_exception(error_);
    return nullptr;
  }

 private:
  void Produce() {
    try {
      for (int64_t n = 0; max_sets_ <= 0 || n < max_sets_; ++n) {
        FrameSet set;
        if (!reader_->Next(&set)) break;
        auto p = processor_->Prepare(std::move(set), prepare_threads_);
        // A frame set already waiting: the consumer is busy for a while, and
        // the stateless stages are done here instead (balancing the threads).
        bool ahead;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ahead = !queue_.empty();
        }
        if (ahead) processor_->PrepareAhead(*p);
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return queue_.size() < capacity_ || stop_; });
        if (stop_) break;
        queue_.push_back(std::move(p));
        changed_.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    changed_.notify_all();
  }

  FrameSetReader* reader_;
  FrameProcessor* processor_;
  int64_t max_sets_;
  int prepare_threads_;
  size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<PreparedFramePtr> queue_;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts once the members above exist
};

// The landmarks' states and, with the truth of the matched subject (`truth`
// null or `subject` -1: none), each used or gated ring's centroid to the
// truth joint it stands for, each used primary's point on its own limb end
// (truth label 16 * subject + segment) or not.
LandmarkRecord ScoreLandmarks(const SubjectOutput& so, const SkeletonSample* truth,
                              int subject) {
  LandmarkRecord r;
  r.state = so.landmark_state;
  for (int side = 0; side < 2; ++side)
    if (r.state[kLmLHand + side] == LandmarkState::kUsed)
      r.hand_on_axis[side] = so.hand_on_axis[side] ? 1 : 0;
  if (truth == nullptr || subject < 0) return r;
  for (int p = 0; p < kRecordPrimaries; ++p) {
    const int label = so.primary_truth_label[p];
    if (r.state[p] == LandmarkState::kUsed && label > 0)
      r.primary_on_truth[p] = label == 16 * subject + PrimarySegment(p) ? 1 : 0;
  }
  if (static_cast<size_t>(subject) >= truth->position.size()) return r;
  for (int k = 0; k < kRecordSecondaries; ++k) {
    const LandmarkState st = r.state[kRecordPrimaries + k];
    const int joint = SecondaryJoint(k);
    if ((st == LandmarkState::kUsed || st == LandmarkState::kGated) &&
        truth->visible[subject][joint])
      r.secondary_truth_m[k] =
          (so.secondary_position[k].cast<double>() - truth->position[subject][joint])
              .norm();
  }
  return r;
}

}  // namespace

RunSummary RunSequence(const fs::path& sequence, const fs::path& out,
                       const PipelineOptions& options, const RunOptions& run_options) {
  std::string why;
  if (!run_options.Check(&why)) throw OptionError("invalid option: " + why);
  options.registry().CheckAll();
  if (!fs::is_directory(sequence)) throw InputError(sequence, "is not a sequence folder");
  const SequenceInfo info = ReadSequenceInfo(sequence / "sequence.yml");
  std::vector<KinectCalibration> calibrations;
  if (!info.foreground_only) {
    for (int k = 0; k < info.kinects; ++k)
      calibrations.push_back(ReadKinectCalibration(
          sequence / "calibration" / ("kinect" + std::to_string(k) + ".yml"), info));
  }
  const fs::path vicon_csv = sequence / "vicon" / "skeleton.csv";
  const fs::path truth_csv = sequence / "truth" / "joints.csv";
  // FORMAT.md: every sequence has its Vicon, a synthetic one its truth (as
  // mkpose info checks); a missing file is bad input, not a run without them.
  // (SkeletonReader names a missing or unreadable CSV.)
  if (info.synthetic && !fs::exists(truth_csv))
    throw InputError(truth_csv, "file not found (sequence.yml says synthetic: 1)");
  const bool has_truth = info.synthetic;
  const ViconCalibration vicon_calibration =
      ReadViconCalibration(sequence / "calibration" / "vicon.yml");
  std::unique_ptr<SkeletonReader> vicon =
      std::make_unique<SkeletonReader>(vicon_csv, info.subjects, vicon_calibration);
  std::unique_ptr<SkeletonReader> truth;
  if (has_truth) truth = std::make_unique<SkeletonReader>(truth_csv, info.subjects, vicon_calibration);
  // Each depth frame's label image is then read (a missing one names its file).
  const bool truth_labels = info.synthetic && !info.foreground_only;
  if (options.mvs_needs_truth_labels() && !info.foreground_only && !truth_labels)
    throw OptionError("mvs.label.previous_source = " + options.mvs_previous_source() +
                      " needs the truth/ label images of a synthetic sequence; " +
                      sequence.string() + " has none");
  if (options.mvs_needs_truth_skeleton() && !info.foreground_only && !has_truth)
    throw OptionError(
        "mvs.label.previous_source = truth_skeleton needs the truth joints " +
        truth_csv.string() + " of a synthetic sequence; there is none");

  ResultsHeader header;
  header.sequence_path = fs::absolute(sequence).lexically_normal().string();
  header.sequence_name = info.name;
  header.subjects = info.subjects;
  header.has_vicon = true;
  header.has_truth = has_truth;
  header.mvs_enabled = options.mvs_enabled();
  header.mvs_available = !info.foreground_only;
  header.kind = info.foreground_only ? "foreground" : "raw";
  header.threads = options.threads;
  header.until = options.until;
  header.options_yaml = options.registry().ToYaml();
  ResultsWriter writer(out, header, run_options.overwrite);

  FrameProcessor processor(info, calibrations, options);
  SubjectMatcher matcher(static_cast<int>(info.subjects.size()));

  std::unique_ptr<FrameSetReader> reader;
  std::vector<ForegroundFile> foreground_files;
  int64_t expected = 0;
  if (info.foreground_only) {
    if (!fs::is_directory(sequence / "foreground"))
      throw InputError(sequence / "foreground", "is missing (foreground-only sequence)");
    foreground_files = ListForegroundClouds(sequence / "foreground");
    expected = static_cast<int64_t>(foreground_files.size());
  } else {
    FrameSetReaderOptions ro;
    ro.read_color = true;
    ro.read_truth_labels = truth_labels;
    reader = std::make_unique<FrameSetReader>(sequence, info, ro);
    expected = CountDepthFrames(sequence / "kinect0" / "INDEX.txt");
  }
  if (run_options.max_frame_sets > 0) expected = std::min<int64_t>(expected, run_options.max_frame_sets);
  const int64_t view_target = run_options.view_frame_set == -2 ? expected / 2 : run_options.view_frame_set;
  bool views_written = run_options.view_frame_set == -1;

  // Two or more threads: the per-view stages of the next frame sets run ahead
  // on a thread of their own (with threads - 1 threads for their views).
  std::unique_ptr<PreparedQueue> queue;
  if (reader && options.threads >= 2)
    queue = std::make_unique<PreparedQueue>(reader.get(), &processor, run_options.max_frame_sets,
                                            std::max(1, options.threads - 1));
  Progress progress("mkpose run " + info.name, expected);
  Stopwatch wall;
  FrameSet set;
  double first_time = NAN;
  int64_t n = 0;
  for (;; ++n) {
    ThrowIfInterrupted();
    if (run_options.max_frame_sets > 0 && n >= run_options.max_frame_sets) break;
    const bool details = !views_written && n >= view_target;
    FrameOutput fo;
    const FrameSet* set_ptr = nullptr;
    PreparedFramePtr prepared;  // alive until views/ are written
    if (info.foreground_only) {
      if (n >= static_cast<int64_t>(foreground_files.size())) break;
      const fs::path& f = foreground_files[n].file;
      const ForegroundCloud cloud = ReadForegroundPcd(f, info.kinects);
      writer.CountDroppedPoints(cloud.dropped_points);
      if (cloud.dropped_points > 0)
        LogWarning(f.string() + ": " + std::to_string(cloud.dropped_points) +
                   " points with non-finite coordinates skipped");
      fo = processor.ProcessForeground(static_cast<int>(n), foreground_files[n].host_time, cloud,
                                       details);
    } else {
      if (queue) {
        prepared = queue->Pop();
      } else if (reader->Next(&set)) {
        prepared = processor.Prepare(std::move(set));
      }
      if (!prepared) break;
      set_ptr = &FrameProcessor::SetOf(*prepared);
      fo = processor.Finish(*prepared, details);
    }
    if (std::isnan(first_time)) first_time = fo.host_time;
    SkeletonSample vs, ts;
    if (vicon) vs = vicon->Sample(fo.host_time);
    if (truth) ts = truth->Sample(fo.host_time);

    std::vector<int> tracks;
    std::vector<JointPositions> joints;
    for (const SubjectOutput& so : fo.subjects) {
      if (!so.has_posture) continue;
      tracks.push_back(so.track);
      joints.push_back(so.joints);
    }
    const SkeletonSample& match_ref = vicon ? vs : ts;
    std::vector<int> matched;
    if (vicon || truth) matched = matcher.Match(tracks, joints, match_ref);
    std::vector<int> subject_of(fo.subjects.size(), -1);

    FrameRecord rec;
    rec.frame_set = fo.frame_set;
    rec.time_s = fo.host_time - first_time;
    rec.host_time_s = fo.host_time;
    rec.time_spread_s = fo.time_spread_s;
    rec.views = fo.views;
    rec.foreground_points = fo.foreground_points;
    rec.cloud_points = fo.cloud_points;
    rec.clusters = fo.clusters;
    rec.humans = fo.humans;
    rec.stage_ms = fo.stage_ms;
    rec.total_ms = fo.total_ms;
    size_t posture_index = 0;
    for (size_t s = 0; s < fo.subjects.size(); ++s) {
      const SubjectOutput& so = fo.subjects[s];
      SubjectRecord sr;
      sr.track = so.track;
      sr.status = so.status;
      sr.blob_points = so.blob_points;
      sr.fit_iterations = so.fit_iterations;
      sr.fit_cost = so.has_posture ? so.fit_cost : NAN;
      if (so.has_posture && !matched.empty()) subject_of[s] = matched[posture_index];
      if (so.has_posture) ++posture_index;
      sr.subject_index = subject_of[s];
      sr.subject = subject_of[s] >= 0 ? info.subjects[subject_of[s]]
                                      : "track" + std::to_string(so.track);
      // Initialisation frame sets are reported apart, never averaged in.
      sr.counted = so.has_posture && so.status != "initialised";
      sr.has_posture = so.has_posture;
      if (so.has_posture)
        for (int j = 0; j < kNumJoints; ++j)
          for (int k = 0; k < 3; ++k) sr.joints_m[j][k] = so.joints[j][k];
      if (so.has_posture && subject_of[s] >= 0) {
        if (vicon) sr.error_vicon_m = JointErrors(so.joints, vs, subject_of[s]);
        if (truth) sr.error_truth_m = JointErrors(so.joints, ts, subject_of[s]);
        // The next frame set labels this blob with the capsules on these.
        if (truth && options.mvs_needs_truth_skeleton() &&
            static_cast<size_t>(subject_of[s]) < ts.visible.size()) {
          const auto& visible = ts.visible[subject_of[s]];
          if (std::all_of(visible.begin(), visible.end(), [](bool v) { return v; }))
            processor.SetTruthSkeleton(so.track, ts.position[subject_of[s]]);
        }
      }
      sr.naive_edges = so.naive_edges;
      sr.refined_edges = so.refined_edges;
      sr.rejected_a = so.rejected_a;
      sr.rejected_b = so.rejected_b;
      sr.rejected_c = so.rejected_c;
      sr.contact_removed = so.contact_removed;
      sr.invalid_naive = so.invalid_naive;
      sr.invalid_refined = so.invalid_refined;
      sr.valid_naive = so.valid_naive;
      sr.valid_refined = so.valid_refined;
      sr.invalid_naive_by_contact = so.invalid_naive_by_contact;
      sr.invalid_refined_by_contact = so.invalid_refined_by_contact;
      sr.label_points = so.label_points;
      sr.unambiguous = so.unambiguous;
      sr.tie = so.tie;
      sr.fallback_3d = so.fallback_3d;
      sr.unlabelled = so.unlabelled;
      sr.vote_truth = so.vote_truth;
      sr.vote_segments = so.vote_segments;
      sr.previous_truth = so.previous_truth;
      sr.previous_segments = so.previous_segments;
      sr.vote_sources = so.vote_sources;
      sr.landmarks = ScoreLandmarks(so, truth ? &ts : nullptr, subject_of[s]);
      rec.subjects.push_back(std::move(sr));
    }
    writer.Add(rec);
    if (details) {
      bool any = false;
      for (const auto& so : fo.subjects) any = any || so.has_posture;
      if (any) {
        WriteViews(writer.dir().string() + ".partial/views", fo,
                   set_ptr, calibrations, info.subjects,
                   subject_of, vicon ? &vs : nullptr, rec.time_s);
        views_written = true;
      }
    }
    if (run_options.progress) progress.Update(n + 1);
  }
  if (run_options.progress) progress.Finish();
  // (Only where a posture could be had: not with --until before it.)
  // (Nor when eval.max_frame_sets stopped the run before the frame set.)
  if (!views_written && run_options.view_frame_set != -1 && options.until == "all" &&
      !(run_options.max_frame_sets > 0 && n <= view_target))
    LogWarning("views/ not written: no frame set from " + std::to_string(view_target) +
               " on had a posture (eval.view_frame_set = " +
               std::to_string(run_options.view_frame_set) + ", " + std::to_string(n) +
               " frame sets)");
  if (n == 0) throw InputError(sequence, "has no frame sets");
  RunSummary summary;
  summary.frame_sets = n;
  summary.wall_seconds = wall.ElapsedS();
  summary.table = writer.Finish(summary.wall_seconds);
  return summary;
}

}  // namespace mkpose
