// Issue 4's acceptance on the synthetic sequences (synth module): foreground
// precision and recall per view against the truth labels, the subject's world
// points against the true body surface, human blobs, the handshake, and the
// table and cabinet never human. The front end uses the *written*
// calibration (with the generator's realistic errors), as a run does.
#include <gtest/gtest.h>

#ifdef MKPOSE_HAVE_SYNTH

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "mkpose/cloud/blobs.h"
#include "mkpose/cloud/cluster.h"
#include "mkpose/cloud/foreground.h"
#include "mkpose/cloud/voxel.h"
#include "mkpose/geometry/body.h"
#include "mkpose/io/kinect.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/sequence.h"
#include "mkpose/synth/scene.h"
#include "mkpose/synth/synth.h"

namespace mkpose {
namespace {

struct ViewScore {
  int64_t tp = 0, fp = 0, fn = 0;
  double precision() const { return tp + fp ? double(tp) / (tp + fp) : 1.0; }
  double recall() const { return tp + fn ? double(tp) / (tp + fn) : 1.0; }
};

struct Outcome {
  int frame_sets = 0, evaluated = 0;
  std::vector<ViewScore> views;
  double surface_sq = 0;
  int64_t surface_n = 0;
  int64_t surface_far = 0;          // points > 10 cm off (wrong association, not noise)
  std::vector<int> humans_per_set;  // after initialisation
  std::vector<std::set<int>> human_ids_per_set;  // track ids incl. merged
  std::vector<int> merged_per_set;               // blobs carrying > 1 track
  int scene_blob_human = 0;                      // human blobs that are mostly scene
  double rms() const { return surface_n ? std::sqrt(surface_sq / surface_n) : 0; }
};

ForegroundOptions TestForegroundOptions() {
  ForegroundOptions o;
  if (std::getenv("MKPOSE_CLOUD_NO_CROSS")) o.cross_view = false;
  return o;
}

// The front end over frame sets; `depth` and `labels` per view; host times for
// the surface check (every 8th set).
class FrontEndRun {
 public:
  FrontEndRun(const std::vector<KinectCalibration>& calibrations,
              SequenceGenerator* truth)
      : fg_(TestForegroundOptions(), calibrations),
        voxels_(VoxelGridOptions{}),
        clusterer_(ClusterOptions{}),
        tracker_(BlobTrackerOptions{}),
        truth_(truth) {
    out_.views.resize(calibrations.size());
  }

  void Add(const std::vector<const ImageF*>& depth,
           const std::vector<const ImageU8*>& labels,
           const std::vector<double>& host_times) {
    const int set = out_.frame_sets++;
    const bool init = fg_.initialised();
    fg_.Process(depth, &cloud_);
    voxels_.Filter(cloud_, &down_, &source_);
    clusterer_.Extract(down_.xyz, &clusters_);
    const auto& blobs = tracker_.Update(down_.xyz, clusters_);
    for (const TrackedBlob& b : blobs) {
      if (!b.human) continue;
      int scene = 0;
      for (int i : b.indices) scene += labels[down_.view[i]]->data[down_.pixel[i]] == 0;
      out_.scene_blob_human += 2 * scene > static_cast<int>(b.indices.size());
    }
    if (const char* dump = std::getenv("MKPOSE_CLOUD_DUMP_SET");
        dump && std::atoi(dump) == set) {
      // For a person to look at: white true positive, grey false negative,
      // dark grey false positive.
      for (size_t k = 0; k < depth.size(); ++k) {
        std::ofstream f(std::string(MKPOSE_TEST_DATA_DIR) + "/synth_score_v" +
                            std::to_string(k) + ".pgm",
                        std::ios::binary);
        const ImageU8& m = fg_.masks()[k];
        f << "P5 " << m.width << " " << m.height << " 255\n";
        for (size_t i = 0; i < m.data.size(); ++i) {
          const bool t = labels[k]->data[i] != 0 && depth[k]->data[i] > 0,
                     fg = m.data[i] != 0;
          f.put(static_cast<char>(t && fg ? 255
                                  : t     ? 128
                                  : fg    ? 60
                                          : (depth[k]->data[i] > 0 ? 20 : 0)));
        }
      }
    }
    // One pixel's history, MKPOSE_CLOUD_TRACE=view,u,v.
    if (const char* tr = std::getenv("MKPOSE_CLOUD_TRACE")) {
      int tk, tu, tv;
      if (std::sscanf(tr, "%d,%d,%d", &tk, &tu, &tv) == 3 && tk >= 0 &&
          tk < static_cast<int>(depth.size())) {
        const int i = tv * depth[tk]->width + tu;
        const ImageF bgd = fg_.model(tk).BackgroundDepth();
        std::printf("trace set %d v%d (%d,%d): d %.3f bg %.3f st %d fg %d label %d\n",
                    set, tk, tu, tv, depth[tk]->data[i], bgd.data[i],
                    fg_.model(tk).last_status()[i], fg_.masks()[tk].data[i] != 0,
                    labels[tk]->data[i]);
      }
    }
    if (!init) return;
    ++out_.evaluated;
    if (std::getenv("MKPOSE_CLOUD_DIAG")) Diagnose(set, depth, labels);
    for (size_t k = 0; k < depth.size(); ++k) {
      const ImageU8& mask = fg_.masks()[k];
      ViewScore& s = out_.views[k];
      const int64_t fp0 = s.fp, fn0 = s.fn;
      for (size_t i = 0; i < depth[k]->data.size(); ++i) {
        if (!(depth[k]->data[i] > 0)) continue;
        const bool t = labels[k]->data[i] != 0, f = mask.data[i] != 0;
        s.tp += t && f;
        s.fp += !t && f;
        s.fn += t && !f;
      }
      if (std::getenv("MKPOSE_CLOUD_VERBOSE") && s.fp - fp0 > 1000) {
        const ImageF bgd = fg_.model(k).BackgroundDepth();
        double sum = 0, n = 0, nvalid_bg = 0;
        for (size_t i = 0; i < mask.data.size(); ++i)
          if (mask.data[i] && labels[k]->data[i] == 0) {
            sum += depth[k]->data[i] - bgd.data[i];
            ++n;
            nvalid_bg += bgd.data[i] > 0;
          }
        std::printf("   mean d - bg over fp %.4f m, fp with a background %.0f of %.0f\n",
                    sum / n, nvalid_bg, n);
        const auto& st = fg_.model(k).last_status();
        int shown = 0;
        for (size_t i = 0; i < mask.data.size() && shown < 6; ++i)
          if (mask.data[i] && labels[k]->data[i] == 0 && st[i] == 1) {
            std::printf("   seed-like px (%zu,%zu) d %.3f bg %.3f\n", i % 640, i / 640,
                        depth[k]->data[i], bgd.data[i]);
            ++shown;
          }
      }
      if (std::getenv("MKPOSE_CLOUD_VERBOSE") && k == 2) {
        const ImageF bgd = fg_.model(k).BackgroundDepth();
        double sum = 0, n = 0, nearer = 0;
        for (size_t i = 0; i < mask.data.size(); ++i)
          if (depth[k]->data[i] > 0 && bgd.data[i] > 0 && labels[k]->data[i] == 0) {
            const double e = depth[k]->data[i] - bgd.data[i];
            sum += e;
            ++n;
            nearer += e < -0.03;
          }
        std::printf("   set %d view 2 scene: mean d - bg %.4f, nearer by 3 cm %.0f\n",
                    set, sum / n, nearer);
      }
      if (std::getenv("MKPOSE_CLOUD_VERBOSE"))
        std::printf("set %d view %zu: fp %lld fn %lld\n", set, k,
                    static_cast<long long>(s.fp - fp0),
                    static_cast<long long>(s.fn - fn0));
    }
    int humans = 0, merged = 0;
    std::set<int> ids;
    for (const TrackedBlob& b : blobs) {
      if (!b.human) continue;
      ++humans;
      merged += !b.merged_with.empty();
      ids.insert(b.track_id);
      ids.insert(b.merged_with.begin(), b.merged_with.end());
    }
    out_.humans_per_set.push_back(humans);
    out_.human_ids_per_set.push_back(ids);
    out_.merged_per_set.push_back(merged);
    if (set % 8 != 0 || truth_ == nullptr) return;
    // Subject points (truth label at their pixel) against the true surface at
    // the exposure time of their view.
    for (size_t k = 0; k < depth.size(); ++k) {
      const SurfaceMesh mesh = truth_->MeshAt(host_times[k]);
      const MeshDistanceField field(mesh);
      for (size_t i = 0; i < cloud_.size(); ++i) {
        if (cloud_.view[i] != k || labels[k]->data[cloud_.pixel[i]] == 0) continue;
        const double d = field.Distance(cloud_.xyz[i].cast<double>(), 0.10);
        if (d >= 0.10) {
          ++out_.surface_far;
          continue;
        }
        out_.surface_sq += d * d;
        ++out_.surface_n;
      }
    }
  }
  const Outcome& outcome() const { return out_; }

  // Where the false positives and negatives are, for a person to read
  // (MKPOSE_CLOUD_DIAG=1): per 0.5 s and view, false positives by place
  // (table top, rest of the table, floor, other scene) x the model's status
  // of the pixel (0 none, N nearer, B beyond, A at an in-cell background);
  // false negatives by status x whether the depth is within the margin of
  // the background (learnt as background). MKPOSE_CLOUD_DIAG_PTS=file.csv
  // also writes every such pixel: set,view,u,v,fg,status,depth,bg,x,y,z.
  void Diagnose(int set, const std::vector<const ImageF*>& depth,
                const std::vector<const ImageU8*>& labels) {
    if (pts_ == nullptr && std::getenv("MKPOSE_CLOUD_DIAG_PTS"))
      pts_ = std::fopen(std::getenv("MKPOSE_CLOUD_DIAG_PTS"), "w");
    const SceneLayout layout;
    const Eigen::Vector3f tl = layout.table_min.cast<float>(),
                          th = layout.table_max.cast<float>();
    for (size_t k = 0; k < depth.size(); ++k) {
      const ImageU8& mask = fg_.masks()[k];
      const MinimumBackground& m = fg_.model(k);
      const ImageF bgd = m.BackgroundDepth();
      const std::vector<uint8_t>& st = m.last_status();
      const BackgroundOptions& bo = m.options();
      std::array<int64_t, 24>& c = diag_[{set / 15, static_cast<int>(k)}];
      for (size_t i = 0; i < mask.data.size(); ++i) {
        const float d = depth[k]->data[i];
        if (!(d > 0)) continue;
        const bool t = labels[k]->data[i] != 0, f = mask.data[i] != 0;
        if (t == f) continue;
        const Eigen::Vector3f p = m.projector().WorldPoint(static_cast<int>(i), d);
        const double bg = bgd.data[i];
        if (pts_ != nullptr)
          std::fprintf(pts_, "%d,%zu,%d,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f\n", set, k,
                       static_cast<int>(i) % mask.width, static_cast<int>(i) / mask.width,
                       f ? 1 : 0, st[i], d, bg, p.x(), p.y(), p.z());
        if (f) {
          const bool table = p.x() > tl.x() - 0.05f && p.x() < th.x() + 0.05f &&
                             p.y() > tl.y() - 0.05f && p.y() < th.y() + 0.05f;
          const int place = table && p.z() > th.z() - 0.1f && p.z() < th.z() + 0.07f ? 0
                            : table                                                  ? 1
                            : p.z() < 0.08f                                          ? 2
                                                                                     : 3;
          ++c[place * 4 + st[i]];
        } else {
          const double margin =
              std::max(bo.min_margin_m, bo.margin_sigmas * bo.noise_coeff * bg * bg);
          ++c[16 + st[i] + 4 * (bg > 0 && std::abs(d - bg) <= margin)];
        }
      }
    }
  }
  ~FrontEndRun() {
    if (pts_ != nullptr) std::fclose(pts_);
    if (diag_.empty()) return;
    std::printf(
        "false positives: |table top|rest of table|floor|other| x status 0,N,B,A; "
        "false negatives: |off the background|at it| x status 0,N,B,A\n");
    for (const auto& [key, c] : diag_) {
      std::printf("t %.1f s view %d FP", key.first * 0.5, key.second);
      for (int j = 0; j < 16; ++j)
        std::printf("%s%lld", j % 4 ? "," : " |", static_cast<long long>(c[j]));
      std::printf("  FN");
      for (int j = 16; j < 24; ++j)
        std::printf("%s%lld", j % 4 ? "," : " |", static_cast<long long>(c[j]));
      std::printf("\n");
    }
  }

 private:
  MultiViewForeground fg_;
  VoxelGrid voxels_;
  EuclideanClusterer clusterer_;
  BlobTracker tracker_;
  SequenceGenerator* truth_;
  Cloud cloud_, down_;
  std::vector<int> source_;
  Clusters clusters_;
  Outcome out_;
  std::map<std::pair<int, int>, std::array<int64_t, 24>> diag_;  // (0.5 s, view)
  FILE* pts_ = nullptr;
};

SynthOptions Options(const std::string& scenario, double seconds) {
  SynthOptions o;
  o.scenario = scenario;
  o.seconds = seconds;
  o.seed = 7;
  return o;
}

// Renders frame sets straight from the generator (no files): frame i of every
// Kinect's depth stream (their starts differ by < 33 ms).
Outcome RunGenerated(const std::string& scenario, double seconds) {
  SequenceGenerator gen(Options(scenario, seconds));
  std::vector<KinectCalibration> calib;
  std::vector<DepthLut> luts;
  for (int k = 0; k < gen.num_kinects(); ++k) {
    calib.push_back(gen.written_calibration(k));
    luts.emplace_back(calib.back().depth);
  }
  FrontEndRun run(calib, &gen);
  size_t n = gen.Frames(0, false).size();
  for (int k = 1; k < gen.num_kinects(); ++k)
    n = std::min(n, gen.Frames(k, false).size());
  std::vector<ImageF> depth(calib.size());
  std::vector<ImageU8> labels(calib.size());
  ImageU16 raw;
  for (size_t i = 0; i < n; ++i) {
    std::vector<const ImageF*> d;
    std::vector<const ImageU8*> l;
    std::vector<double> times;
    for (int k = 0; k < gen.num_kinects(); ++k) {
      const double t = gen.Frames(k, false)[i].host_time;
      gen.RenderDepth(k, t, i, &raw, &labels[k]);
      depth[k] = DecodeDepth(raw, luts[k]);
      d.push_back(&depth[k]);
      l.push_back(&labels[k]);
      times.push_back(t);
    }
    run.Add(d, l, times);
  }
  return run.outcome();
}

void Print(const std::string& name, const Outcome& o) {
  int with = 0;
  for (int h : o.humans_per_set) with += h > 0;
  std::printf(
      "%s: %d frame sets, %d evaluated, human in %d, surface RMS %.4f m (%lld points, "
      "%lld > 10 cm)\n",
      name.c_str(), o.frame_sets, o.evaluated, with, o.rms(),
      static_cast<long long>(o.surface_n), static_cast<long long>(o.surface_far));
  for (size_t k = 0; k < o.views.size(); ++k)
    std::printf("  view %zu: precision %.4f recall %.4f (%lld subject pixels)\n", k,
                o.views[k].precision(), o.views[k].recall(),
                static_cast<long long>(o.views[k].tp + o.views[k].fn));
}

void ExpectAcceptance(const std::string& name, const Outcome& o, int subjects) {
  Print(name, o);
  ASSERT_GT(o.evaluated, 20);
  for (size_t k = 0; k < o.views.size(); ++k) {
    EXPECT_GE(o.views[k].precision(), 0.98) << name << " view " << k;
    EXPECT_GE(o.views[k].recall(), 0.95) << name << " view " << k;
  }
  EXPECT_LT(o.rms(), 0.02) << name << ": subject points vs the true surface";
  EXPECT_LT(o.surface_far, o.surface_n / 100) << name;
  int with = 0;
  for (int h : o.humans_per_set) with += h > 0;
  EXPECT_GE(with, 0.99 * o.evaluated) << name << ": frame sets with a human blob";
  EXPECT_EQ(o.scene_blob_human, 0)
      << name << ": a blob of the scene (table, cabinet) was human";
  (void)subjects;
}

// Through the files: the generator writes the sequence, io reads it back.
TEST(SynthFrontEnd, TposeThroughFiles) {
  const std::filesystem::path dir =
      std::filesystem::path(MKPOSE_TEST_DATA_DIR) / "cloud_tpose";
  SynthOptions o = Options("tpose", 2.5);
  o.depth_encoding = "raw11_packed";  // smaller files
  WriteSequence(o, dir);
  SequenceGenerator truth(o);
  const SequenceInfo info = ReadSequenceInfo(dir / "sequence.yml");
  std::vector<KinectCalibration> calib;
  std::vector<DepthLut> luts;
  for (int k = 0; k < info.kinects; ++k) {
    calib.push_back(ReadKinectCalibration(
        dir / "calibration" / ("kinect" + std::to_string(k) + ".yml"), info));
    luts.emplace_back(calib.back().depth);
  }
  FrameSetReaderOptions ro;
  ro.read_color = false;
  ro.read_truth_labels = true;
  FrameSetReader reader(dir, info, ro);
  FrontEndRun run(calib, &truth);
  FrameSet set;
  std::vector<ImageF> depth(info.kinects);
  while (reader.Next(&set)) {
    std::vector<const ImageF*> d(info.kinects, nullptr);
    std::vector<const ImageU8*> l(info.kinects, nullptr);
    std::vector<double> times(info.kinects, 0);
    bool complete = true;
    for (const KinectFrame& f : set.views) {
      if (!f.has_depth || f.truth_labels.empty()) {
        complete = false;
        continue;
      }
      depth[f.kinect] = DecodeDepth(f.raw_depth, luts[f.kinect]);
      d[f.kinect] = &depth[f.kinect];
      l[f.kinect] = &f.truth_labels;
      times[f.kinect] = f.depth_host_time;
    }
    if (!complete) continue;  // the acceptance counts complete frame sets
    run.Add(d, l, times);
  }
  ExpectAcceptance("tpose (files)", run.outcome(), 1);
  std::filesystem::remove_all(dir);
}

TEST(SynthFrontEnd, HandOnHip) {
  ExpectAcceptance("hand_on_hip", RunGenerated("hand_on_hip", 3.0), 1);
}

// A hand passes close to the table while turning; the table top is known to
// be scene by then and is not grown into (BackgroundOptions::scene_frames).
// Measured 2026-12-12, seed 7: precision 100.0% in every view (97.9-99.3%
// before the scene evidence), recall 96.7-97.6%; human blob in every frame
// set, surface RMS 1.1 cm, table never human.
TEST(SynthFrontEnd, Turn) { ExpectAcceptance("turn", RunGenerated("turn", 3.2), 1); }

// The generator's handshake: two human tracks before it, one blob carrying
// both ids during it, two blobs with the same ids after the workers let go
// (back in the T-pose from ~4.4 s).
Outcome TwoWorkers() {
  static const Outcome* o = new Outcome(RunGenerated("two_workers", 5.0));
  return *o;
}

// A forearm comes down near the table top (not grown into: it is known to be
// scene by then), and the near worker's arm passes in front of the far
// worker's still hips during the handshake (found again after it: the still
// mark survives the occlusion and the invalid depth at its edges). Measured
// 2026-12-12, seed 7: precision 99.6-100.0% and recall 96.1-97.9% per view
// (before: precision 92.6-99.5%, recall 93.8-97.1%).
TEST(SynthFrontEnd, TwoWorkersPrecisionRecall) {
  const Outcome o = TwoWorkers();
  Print("two_workers", o);
  for (size_t k = 0; k < o.views.size(); ++k) {
    EXPECT_GE(o.views[k].precision(), 0.98) << "view " << k;
    EXPECT_GE(o.views[k].recall(), 0.95) << "view " << k;
  }
}

TEST(SynthFrontEnd, TwoWorkersHandshake) {
  const Outcome o = TwoWorkers();
  Print("two_workers", o);
  ASSERT_GT(o.evaluated, 40);
  EXPECT_LT(o.rms(), 0.02);
  EXPECT_EQ(o.scene_blob_human, 0);
  // Just after initialisation (1 s, still in the T-pose): two humans.
  const std::set<int> before = o.human_ids_per_set[0];
  EXPECT_EQ(before.size(), 2u);
  EXPECT_EQ(o.humans_per_set[0], 2);
  // Every later frame set: the same two ids, separate or merged.
  int merged = 0;
  for (size_t i = 0; i < o.human_ids_per_set.size(); ++i) {
    EXPECT_EQ(o.human_ids_per_set[i], before) << "frame set " << i;
    merged += o.merged_per_set[i];
  }
  EXPECT_GT(merged, 10) << "the handshake should merge the two blobs";
  // After the handshake (the last 0.3 s): apart again, the same two ids.
  const size_t n = o.human_ids_per_set.size();
  ASSERT_GT(n, 10u);
  for (size_t i = n - 10; i < n; ++i) {
    EXPECT_EQ(o.merged_per_set[i], 0) << "frame set " << i << " still merged";
    EXPECT_EQ(o.humans_per_set[i], 2) << "frame set " << i;
    EXPECT_EQ(o.human_ids_per_set[i], before) << "frame set " << i;
  }
  std::printf("two_workers: merged in %d frame sets\n", merged);
}

}  // namespace
}  // namespace mkpose

#endif  // MKPOSE_HAVE_SYNTH
