#include "mkpose/eval/results_writer.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "mkpose/eval/json.h"
#include "mkpose/eval/report.h"
#include "mkpose/eval/results_io.h"
#include "mkpose/geodesic/landmarks.h"
#include "mkpose/util/error.h"
#include "mkpose/util/file.h"

namespace mkpose {

namespace fs = std::filesystem;

namespace {

constexpr const char* kStageNames[kNumStages] = {
    "decode", "background", "foreground", "voxel", "cluster", "blobs", "graph",
    "agex",   "landmarks",  "fit",        "label", "flow",    "vote",  "refine"};

// The paper's figures (sec. 3), shown beside ours in report.md.
constexpr double kPaperMedianErrorM = 0.149;
constexpr double kPaperStdErrorM = 0.082;
constexpr double kPaperLatencyMs = 570.40;
constexpr double kPaperRateHz = 8.37;
constexpr double kPaperFewerEdgesPct = 24;
constexpr double kPaperInvalidPct = 3;
constexpr double kPaperUnambiguousPct = 61;
constexpr double kPaperTiePct = 13;

std::string F6(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  return buf;
}
std::string I(int64_t v) { return v < 0 ? "" : std::to_string(v); }

Json StatsJson(const StreamingStats& s) {
  Json j = Json::Object();
  j.Set("median", Json::NumberOrNull(s.count() ? std::round(s.Quantile(0.5) * 1e6) / 1e6 : NAN));
  j.Set("mean", Json::NumberOrNull(s.count() ? std::round(s.mean() * 1e6) / 1e6 : NAN));
  j.Set("std", Json::NumberOrNull(s.count() ? std::round(s.std() * 1e6) / 1e6 : NAN));
  j.Set("p90", Json::NumberOrNull(s.count() ? std::round(s.Quantile(0.9) * 1e6) / 1e6 : NAN));
  j.Set("n", s.count());
  return j;
}

// Landmark l of a LandmarkRecord: primaries then secondaries.
const char* LandmarkName(int l) {
  return l < kRecordPrimaries ? PrimaryName(l) : SecondaryName(l - kRecordPrimaries);
}

double Pct(int64_t num, int64_t den) {
  return den > 0 ? std::round(1e4 * static_cast<double>(num) / den) / 1e2 : NAN;
}

}  // namespace

const char* LandmarkStateName(LandmarkState s) {
  switch (s) {
    case LandmarkState::kNotSought:
      return "";
    case LandmarkState::kNone:
      return "none";
    case LandmarkState::kGated:
      return "gated";
    case LandmarkState::kUsed:
      return "used";
  }
  return "?";
}

bool ResultsWriter::AnyLandmarkSought() const {
  for (const LandmarkSums& sum : landmark_sums_)
    if (sum.sought > 0) return true;
  return false;
}

const char* StageName(int stage) {
  return stage >= 0 && stage < kNumStages ? kStageNames[stage] : "?";
}

std::array<StreamingStats, kNumStages> ResultsWriter::MakeStageStats() {
  std::array<StreamingStats, kNumStages> a;
  a.fill(StreamingStats(5000.0, 0.05));
  return a;
}

namespace {

// True when `inner` is `outer` or lies inside it (both made absolute, with
// symbolic links resolved as far as they exist).
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(inner), ec);
  if (ec) return false;
  const fs::path b = fs::weakly_canonical(fs::absolute(outer), ec);
  if (ec) return false;
  auto ia = a.begin(), ib = b.begin();
  for (; ib != b.end() && !ib->empty(); ++ia, ++ib)
    if (ia == a.end() || *ia != *ib) return false;
  return true;
}

// "dir/" names dir: without the trailing separator DIR.partial is dir's
// sibling, not a hidden ".partial" inside it that Finish() could not rename.
fs::path NamedFolder(const fs::path& dir) {
  fs::path out = dir.lexically_normal();
  if (out.filename().empty() && out.has_parent_path() && out != out.root_path())
    out = out.parent_path();
  return out;
}

}  // namespace

ResultsWriter::ResultsWriter(const fs::path& dir, const ResultsHeader& header,
                             bool overwrite)
    : dir_(NamedFolder(dir)), partial_(dir_.string() + ".partial"), header_(header) {
  for (const auto& s : header.subjects) Subject(s);
  std::error_code ec;
  if (!header.sequence_path.empty() && IsWithin(header.sequence_path, dir_))
    throw InputError(dir_, "is or contains the sequence " + header.sequence_path +
                               ": choose another --out");
  if (fs::exists(dir_)) {
    if (!fs::is_directory(dir_)) throw InputError(dir_, "exists and is not a folder");
    if (!fs::is_empty(dir_) && !overwrite)
      throw InputError(dir_, "exists and is not empty (remove it, or choose another --out)");
    // Only what mkpose run wrote (results_io's check); a DIR.partial is
    // cleared below only when it holds nothing or a run's first file.
    if (!fs::is_empty(dir_) && !IsCompleteResults(dir_))
      throw InputError(dir_,
                       "is not a results folder (not a complete one: config.yml, "
                       "joints.csv, summary.json): --overwrite replaces only what mkpose "
                       "run wrote");
  }
  if (fs::exists(partial_) &&
      !(fs::is_directory(partial_) &&
        (fs::is_empty(partial_) || fs::is_regular_file(partial_ / "config.yml"))))
    throw InputError(partial_,
                     "exists and is not the folder of an unfinished mkpose run; "
                     "remove it, or choose another --out");
  fs::remove_all(partial_, ec);
  // The parents --out names that do not exist yet are made, and removed
  // again with DIR.partial when the run fails: the highest of them.
  const fs::path absolute_partial = fs::absolute(partial_).lexically_normal();
  for (fs::path q = absolute_partial.parent_path(); !q.empty() && !fs::exists(q);
       q = q.parent_path()) {
    created_parents_ = q;
    if (q == q.parent_path()) break;
  }
  if (!fs::create_directories(partial_, ec) || ec) {
    RemovePartial();
    throw InputError(partial_, "cannot be created: " + ec.message());
  }
  try {
    OpenFiles();
  } catch (...) {
    RemovePartial();
    throw;
  }
}

void ResultsWriter::RemovePartial() {
  frames_.close();
  postures_.close();
  graph_.close();
  labels_.close();
  segments_.close();
  landmarks_.close();
  std::error_code ec;
  fs::remove_all(partial_, ec);
  if (created_parents_.empty()) return;
  // Up to the highest parent made, each only when empty (fs::remove).
  for (fs::path q = fs::absolute(partial_).lexically_normal().parent_path();;
       q = q.parent_path()) {
    if (!fs::remove(q, ec)) return;
    if (q == created_parents_ || q == q.parent_path()) return;
  }
}

void ResultsWriter::OpenFiles() {
  WriteText(partial_ / "config.yml", ConfigYaml());
  frames_ = OpenOut(partial_ / "frames.csv");
  frames_ << "frame_set,time_s,time_spread_s,views,foreground_points,cloud_points,clusters,"
             "humans,subject,track,status,blob_points,fit_iterations,fit_cost";
  for (int j = 0; j < kNumJoints; ++j) frames_ << ",err_" << JointName(j);
  for (int j = 0; j < kNumJoints; ++j) frames_ << ",terr_" << JointName(j);
  frames_ << ",naive_edges,refined_edges";
  for (int s = 0; s < kNumStages; ++s) frames_ << ",ms_" << kStageNames[s];
  frames_ << ",ms_total\n";
  postures_ = OpenOut(partial_ / "postures.csv");
  postures_ << "frame_set,time_s,host_time_s,subject,track,status";
  for (int j = 0; j < kNumJoints; ++j)
    for (const char* axis : {"_x", "_y", "_z"}) postures_ << ',' << JointName(j) << axis;
  postures_ << '\n';
  landmarks_ = OpenOut(partial_ / "landmarks.csv");
  landmarks_ << "frame_set,subject";
  for (int l = 0; l < kRecordPrimaries + kRecordSecondaries; ++l)
    landmarks_ << ',' << LandmarkName(l);
  for (int k = 0; k < kRecordSecondaries; ++k)
    landmarks_ << ',' << SecondaryName(k) << "_truth_m";
  for (int p = 0; p < kRecordPrimaries; ++p)
    landmarks_ << ',' << PrimaryName(p) << "_on_truth";
  landmarks_ << ",LHand_on_axis,RHand_on_axis\n";
  if (header_.mvs_enabled && header_.mvs_available) {
    graph_ = OpenOut(partial_ / "graph.csv");
    graph_ << "frame_set,subject,naive_edges,refined_edges,rejected_a,rejected_b,rejected_c,"
              "contact_removed,invalid_naive,invalid_refined,valid_naive,valid_refined\n";
    labels_ = OpenOut(partial_ / "labels.csv");
    labels_
        << "frame_set,subject,points,unambiguous,tie,fallback_3d,unlabelled,truth_known,"
           "truth_correct,contact_points,contact_correct,contact_incompatible,"
           "previous_truth_known,previous_truth_correct,previous_contact_points,"
           "previous_contact_correct,previous_contact_incompatible,votes_known,"
           "votes_incompatible,votes_inherited,votes_spilled\n";
    segments_ = OpenOut(partial_ / "segments.csv");
    segments_
        << "frame_set,subject,segment,truth_points,labelled_points,correct,offset_m,"
           "previous_truth_points,previous_labelled_points,previous_correct,"
           "previous_offset_m\n";
  }
}

ResultsWriter::~ResultsWriter() {
  if (!finished_) RemovePartial();
}

ResultsWriter::SubjectStats& ResultsWriter::Subject(const std::string& name) {
  auto it = subjects_.find(name);
  if (it == subjects_.end()) {
    subject_order_.push_back(name);
    it = subjects_.emplace(name, SubjectStats()).first;
  }
  return it->second;
}

void ResultsWriter::TruthSums::Add(const LabelTruth& t) {
  if (!t.scored()) return;
  known += t.known;
  correct += t.correct;
  contact_points += t.contact_points;
  contact_correct += t.contact_correct;
  contact_incompatible += t.contact_incompatible;
}

void ResultsWriter::VoteSums::Add(const VoteTruth& t) {
  if (!t.scored()) return;
  votes += t.votes;
  incompatible += t.incompatible;
  inherited += t.inherited;
  spilled += t.spilled;
}

void ResultsWriter::Add(const FrameRecord& r) {
  ++frame_sets_;
  for (int s = 0; s < kNumStages; ++s) stage_ms_[s].Add(r.stage_ms[s]);
  total_ms_.Add(r.total_ms);
  std::ostringstream common;
  common << r.frame_set << ',' << F6(r.time_s) << ',' << F6(r.time_spread_s) << ',' << r.views
         << ',' << r.foreground_points << ',' << r.cloud_points << ',' << r.clusters << ','
         << r.humans;
  std::ostringstream timing;
  for (int s = 0; s < kNumStages; ++s) timing << ',' << F6(r.stage_ms[s]);
  timing << ',' << F6(r.total_ms) << '\n';

  bool any_posture = false, any_vicon = false;
  if (r.subjects.empty()) {
    ++no_human_;
    frames_ << common.str() << ",,,no_human,,,";
    for (int j = 0; j < 2 * kNumJoints; ++j) frames_ << ',';
    frames_ << ",," << timing.str();
  }
  for (const SubjectRecord& s : r.subjects) {
    if (s.status == "not_initialised") ++not_initialised_;
    if (s.status == "initialised") ++initialisation_;
    if (s.status == "fit_failed") ++fit_failed_;
    if (s.status == "lost") ++lost_;
    frames_ << common.str() << ',' << s.subject << ',' << s.track << ',' << s.status << ','
            << s.blob_points << ',' << s.fit_iterations << ',' << F6(s.fit_cost);
    for (int j = 0; j < kNumJoints; ++j) frames_ << ',' << F6(s.error_vicon_m[j]);
    for (int j = 0; j < kNumJoints; ++j) frames_ << ',' << F6(s.error_truth_m[j]);
    frames_ << ',' << I(s.naive_edges) << ',' << I(s.refined_edges) << timing.str();
    if (s.has_posture) {
      postures_ << r.frame_set << ',' << F6(r.time_s) << ',' << F6(r.host_time_s) << ','
                << s.subject << ',' << s.track << ',' << s.status;
      for (const auto& p : s.joints_m)
        postures_ << ',' << F6(p[0]) << ',' << F6(p[1]) << ',' << F6(p[2]);
      postures_ << '\n';
    }
    if (s.counted) {
      any_posture = true;
      SubjectStats& st = Subject(s.subject);
      ++st.frame_sets_with_posture;
      for (int j = 0; j < kNumJoints; ++j) {
        if (std::isfinite(s.error_vicon_m[j])) {
          st.joints[j].vicon.Add(s.error_vicon_m[j]);
          st.all.vicon.Add(s.error_vicon_m[j]);
          overall_.vicon.Add(s.error_vicon_m[j]);
          any_vicon = true;
        } else {
          ++st.vicon_not_evaluated;  // FORMAT.md: not evaluated, and counted
          ++vicon_not_evaluated_;
        }
        if (std::isfinite(s.error_truth_m[j])) {
          st.joints[j].truth.Add(s.error_truth_m[j]);
          st.all.truth.Add(s.error_truth_m[j]);
          overall_.truth.Add(s.error_truth_m[j]);
        }
      }
    }
    {
      const LandmarkRecord& lm = s.landmarks;
      landmarks_ << r.frame_set << ',' << s.subject;
      for (LandmarkState st : lm.state) landmarks_ << ',' << LandmarkStateName(st);
      for (double d : lm.secondary_truth_m) landmarks_ << ',' << F6(d);
      // 1, 0, or empty where not known.
      auto flag = [](int8_t o) { return o < 0 ? "" : o ? "1" : "0"; };
      for (int8_t o : lm.primary_on_truth) landmarks_ << ',' << flag(o);
      for (int8_t o : lm.hand_on_axis) landmarks_ << ',' << flag(o);
      landmarks_ << '\n';
      for (int l = 0; l < kRecordPrimaries + kRecordSecondaries; ++l) {
        const LandmarkState st = lm.state[l];
        if (st == LandmarkState::kNotSought) continue;
        LandmarkSums& sum = landmark_sums_[l];
        ++sum.sought;
        sum.used += st == LandmarkState::kUsed;
        sum.gated += st == LandmarkState::kGated;
        if (l < kRecordPrimaries) {
          if (lm.primary_on_truth[l] >= 0) {
            ++sum.truth_known;
            sum.on_truth += lm.primary_on_truth[l];
          }
        } else if (std::isfinite(lm.secondary_truth_m[l - kRecordPrimaries])) {
          (st == LandmarkState::kUsed ? sum.used_truth_m : sum.gated_truth_m)
              .Add(lm.secondary_truth_m[l - kRecordPrimaries]);
        }
      }
    }
    if (graph_.is_open() && s.naive_edges >= 0 && s.refined_edges >= 0) {
      graph_ << r.frame_set << ',' << s.subject << ',' << s.naive_edges << ',' << s.refined_edges
             << ',' << I(s.rejected_a) << ',' << I(s.rejected_b) << ',' << I(s.rejected_c)
             << ',' << I(s.contact_removed) << ',' << I(s.invalid_naive) << ','
             << I(s.invalid_refined) << ',' << I(s.valid_naive) << ',' << I(s.valid_refined)
             << '\n';
      ++graph_rows_;
      naive_sum_ += s.naive_edges;
      refined_sum_ += s.refined_edges;
      rejected_sum_[0] += std::max<int64_t>(0, s.rejected_a);
      rejected_sum_[1] += std::max<int64_t>(0, s.rejected_b);
      rejected_sum_[2] += std::max<int64_t>(0, s.rejected_c);
      contact_removed_sum_ += std::max<int64_t>(0, s.contact_removed);
      if (s.invalid_naive >= 0 && s.invalid_refined >= 0 && s.valid_naive >= 0 &&
          s.valid_refined >= 0) {
        ++truth_graph_rows_;
        invalid_naive_sum_ += s.invalid_naive;
        invalid_refined_sum_ += s.invalid_refined;
        valid_naive_sum_ += s.valid_naive;
        valid_refined_sum_ += s.valid_refined;
        for (int c = 0; c < kNumContactCells; ++c) {
          contact_naive_sum_[c] += s.invalid_naive_by_contact[c];
          contact_refined_sum_[c] += s.invalid_refined_by_contact[c];
        }
      }
    }
    if (labels_.is_open() && s.label_points >= 0) {
      labels_ << r.frame_set << ',' << s.subject << ',' << s.label_points << ','
              << s.unambiguous << ',' << s.tie << ',' << s.fallback_3d << ','
              << s.unlabelled;
      // The vote's labels against the truth, then the previous blob's: five
      // cells each, empty where not scored.
      for (const LabelTruth* t : {&s.vote_truth, &s.previous_truth}) {
        if (t->scored())
          labels_ << ',' << t->known << ',' << t->correct << ',' << t->contact_points
                  << ',' << t->contact_correct << ',' << t->contact_incompatible;
        else
          labels_ << ",,,,,";
      }
      // Where the vote's wrong votes came from: four cells, empty where not
      // scored.
      const VoteTruth& vs = s.vote_sources;
      if (vs.scored())
        labels_ << ',' << vs.votes << ',' << vs.incompatible << ',' << vs.inherited << ','
                << vs.spilled;
      else
        labels_ << ",,,,";
      labels_ << '\n';
      vote_truth_.Add(s.vote_truth);
      previous_truth_.Add(s.previous_truth);
      vote_sources_.Add(vs);
      if (s.vote_truth.scored()) {
        for (int k = 0; k < kNumSegments; ++k) {
          segment_known_[k] += s.vote_segments.known[k];
          segment_correct_[k] += s.vote_segments.correct[k];
        }
        WriteSegmentRows(r.frame_set, s);
      }
      label_points_ += s.label_points;
      unambiguous_ += s.unambiguous;
      tie_ += s.tie;
      fallback_ += s.fallback_3d;
      unlabelled_ += s.unlabelled;
    }
  }
  if (any_posture) ++with_posture_;
  if (any_posture && !any_vicon) ++frame_sets_without_vicon_;
  CheckWritten(frames_, partial_ / "frames.csv");
  CheckWritten(postures_, partial_ / "postures.csv");
  CheckWritten(landmarks_, partial_ / "landmarks.csv");
  CheckWritten(graph_, partial_ / "graph.csv");
  CheckWritten(labels_, partial_ / "labels.csv");
  CheckWritten(segments_, partial_ / "segments.csv");
}

std::string ResultsWriter::ConfigYaml() const {
  std::ostringstream s;
  s << "mkpose_version: " << MKPOSE_VERSION_STRING << "\n";
  s << "sequence: " << header_.sequence_path << "\n";
  s << "sequence_name: " << header_.sequence_name << "\n";
  s << "kind: " << header_.kind << "\n";
  s << "threads: " << header_.threads << "\n";
  s << "until: " << header_.until << "\n";
  s << "options:\n";
  std::istringstream lines(header_.options_yaml);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) s << "  " << line << "\n";
  return s.str();
}

std::string ResultsWriter::JointsCsv() const {
  std::ostringstream s;
  s << "subject,joint,median_m,mean_m,std_m,p90_m,frames,truth_median_m,truth_mean_m,"
       "truth_std_m,truth_p90_m,truth_frames\n";
  auto row = [&](const std::string& subject, const char* joint, const JointStats& js) {
    s << subject << ',' << joint << ',' << F6(js.vicon.Quantile(0.5)) << ','
      << F6(js.vicon.mean()) << ',' << F6(js.vicon.std()) << ',' << F6(js.vicon.Quantile(0.9))
      << ',' << js.vicon.count() << ',';
    if (header_.has_truth) {
      s << F6(js.truth.Quantile(0.5)) << ',' << F6(js.truth.mean()) << ','
        << F6(js.truth.std()) << ',' << F6(js.truth.Quantile(0.9)) << ',' << js.truth.count();
    } else {
      s << ",,,,";
    }
    s << '\n';
  };
  for (const auto& name : subject_order_) {
    const SubjectStats& st = subjects_.at(name);
    for (int j = 0; j < kNumJoints; ++j) row(name, JointName(j), st.joints[j]);
    row(name, "All", st.all);
  }
  return s.str();
}

std::string ResultsWriter::LatencyCsv() const {
  std::ostringstream s;
  s << "stage,median_ms,p90_ms,max_ms,cumulative_median_ms\n";
  double cumulative = 0;
  for (int st = 0; st < kNumStages; ++st) {
    const StreamingStats& x = stage_ms_[st];
    const double median = x.count() ? x.Quantile(0.5) : 0.0;
    cumulative += median;
    s << kStageNames[st] << ',' << F6(median) << ',' << F6(x.count() ? x.Quantile(0.9) : 0.0)
      << ',' << F6(x.count() ? x.max() : 0.0) << ',' << F6(cumulative) << '\n';
  }
  s << "total," << F6(total_ms_.Quantile(0.5)) << ',' << F6(total_ms_.Quantile(0.9)) << ','
    << F6(total_ms_.max()) << ',' << F6(total_ms_.Quantile(0.5)) << '\n';
  return s.str();
}

Json ResultsWriter::GraphBlock() const {
  if (!(header_.mvs_enabled && header_.mvs_available && graph_rows_ > 0)) return Json();
  Json g = Json::Object();
  g.Set("naive_edges_mean",
        std::round(static_cast<double>(naive_sum_) / graph_rows_ * 100) / 100);
  g.Set("refined_edges_mean",
        std::round(static_cast<double>(refined_sum_) / graph_rows_ * 100) / 100);
  g.Set("fewer_edges_pct",
        Json::NumberOrNull(Pct(naive_sum_ - refined_sum_, naive_sum_)));
  g.Set("rejected_a_pct", Json::NumberOrNull(Pct(rejected_sum_[0], naive_sum_)));
  g.Set("rejected_b_pct", Json::NumberOrNull(Pct(rejected_sum_[1], naive_sum_)));
  g.Set("rejected_c_pct", Json::NumberOrNull(Pct(rejected_sum_[2], naive_sum_)));
  g.Set("contact_removed_pct", Json::NumberOrNull(Pct(contact_removed_sum_, naive_sum_)));
  const bool truth = truth_graph_rows_ > 0;
  g.Set("invalid_naive_pct",
        truth ? Json::NumberOrNull(Pct(invalid_naive_sum_, naive_sum_)) : Json());
  g.Set("invalid_refined_pct",
        truth ? Json::NumberOrNull(Pct(invalid_refined_sum_, refined_sum_)) : Json());
  g.Set(
      "invalid_kept_pct",
      truth ? Json::NumberOrNull(Pct(invalid_refined_sum_, invalid_naive_sum_)) : Json());
  g.Set("valid_kept_pct",
        truth ? Json::NumberOrNull(Pct(valid_refined_sum_, valid_naive_sum_)) : Json());
  // Which self-contacts the invalid edges cross, most naive edges first (ties
  // in cell order): where the refinement succeeds and where it does not.
  if (truth) {
    std::vector<int> cells;
    for (int c = 0; c < kNumContactCells; ++c)
      if (contact_naive_sum_[c] > 0 || contact_refined_sum_[c] > 0) cells.push_back(c);
    std::stable_sort(cells.begin(), cells.end(), [&](int a, int b) {
      return contact_naive_sum_[a] > contact_naive_sum_[b];
    });
    Json contacts = Json::Object();
    for (int c : cells) {
      Json e = Json::Object();
      e.Set("naive", static_cast<double>(contact_naive_sum_[c]));
      e.Set("refined", static_cast<double>(contact_refined_sum_[c]));
      e.Set("kept_pct",
            Json::NumberOrNull(Pct(contact_refined_sum_[c], contact_naive_sum_[c])));
      contacts.Set(ContactName(c), e);
    }
    g.Set("invalid_by_contact", contacts);
  } else {
    g.Set("invalid_by_contact", Json());
  }
  return g;
}

std::string ResultsWriter::SummaryJson(double wall_seconds) const {
  Json j = Json::Object();
  j.Set("mkpose_version", MKPOSE_VERSION_STRING);
  j.Set("sequence", header_.sequence_name);
  j.Set("kind", header_.kind);
  j.Set("frame_sets", frame_sets_);
  j.Set("frame_sets_with_posture", with_posture_);
  j.Set("frame_sets_no_human", no_human_);
  j.Set("frame_sets_not_initialised", not_initialised_);
  j.Set("frame_sets_initialisation", initialisation_);
  j.Set("frame_sets_fit_failed", fit_failed_);
  j.Set("frame_sets_lost", lost_);
  if (header_.kind == "foreground") j.Set("foreground_points_dropped", dropped_points_);
  j.Set("error_vicon_m", header_.has_vicon ? StatsJson(overall_.vicon) : Json());
  if (header_.has_vicon) {
    Json missing = Json::Object();
    missing.Set("frame_sets", frame_sets_without_vicon_);
    missing.Set("joint_samples", vicon_not_evaluated_);
    j.Set("vicon_not_evaluated", missing);
  } else {
    j.Set("vicon_not_evaluated", Json());
  }
  j.Set("error_truth_m", header_.has_truth ? StatsJson(overall_.truth) : Json());
  Json per_joint = Json::Object();
  // Per joint over all subjects (the paper's Fig. 3 has one subject).
  for (int jt = 0; jt < kNumJoints; ++jt) {
    StreamingStats merged;
    for (const auto& name : subject_order_) merged.Merge(subjects_.at(name).joints[jt].vicon);
    Json e = StatsJson(merged);
    per_joint.Set(JointName(jt), e);
  }
  j.Set("per_joint_vicon_m", per_joint);
  Json subjects = Json::Object();
  for (const auto& name : subject_order_) {
    const SubjectStats& st = subjects_.at(name);
    Json sj = Json::Object();
    sj.Set("error_vicon_m", StatsJson(st.all.vicon));
    sj.Set("error_truth_m", header_.has_truth ? StatsJson(st.all.truth) : Json());
    sj.Set("frame_sets_with_posture", st.frame_sets_with_posture);
    sj.Set("vicon_not_evaluated_joint_samples",
           header_.has_vicon ? Json(st.vicon_not_evaluated) : Json());
    subjects.Set(name, sj);
  }
  j.Set("subjects", subjects);
  j.Set("fps", Json::NumberOrNull(wall_seconds > 0 ? std::round(frame_sets_ / wall_seconds * 100) / 100 : NAN));
  Json latency = Json::Object();
  latency.Set("median", Json::NumberOrNull(std::round(total_ms_.Quantile(0.5) * 1000) / 1000));
  latency.Set("p90", Json::NumberOrNull(std::round(total_ms_.Quantile(0.9) * 1000) / 1000));
  j.Set("latency_ms", latency);
  j.Set("mvs_enabled", header_.mvs_enabled);
  j.Set("mvs_available", header_.mvs_available);
  j.Set("graph", GraphBlock());
  if (header_.mvs_enabled && header_.mvs_available && label_points_ > 0) {
    Json l = Json::Object();
    l.Set("unambiguous_pct", Json::NumberOrNull(Pct(unambiguous_, label_points_)));
    l.Set("tie_pct", Json::NumberOrNull(Pct(tie_, label_points_)));
    l.Set("fallback_3d_pct", Json::NumberOrNull(Pct(fallback_, label_points_)));
    l.Set("unlabelled_pct", Json::NumberOrNull(Pct(unlabelled_, label_points_)));
    // Against the truth labels, null without them: the vote's labels, by
    // segment, at the self-contacts (points with an edge the truth calls
    // invalid); then the previous blob's labels the vote started from.
    const TruthSums& v = vote_truth_;
    const TruthSums& p = previous_truth_;
    const bool vote = v.known > 0, previous = p.known > 0;
    auto pct = [](bool on, int64_t part, int64_t whole) {
      return on ? Json::NumberOrNull(Pct(part, whole)) : Json();
    };
    l.Set("truth_correct_pct", pct(vote, v.correct, v.known));
    Json seg = Json::Object();
    for (int k = 0; k < kNumSegments; ++k)
      seg.Set(SegmentName(k + 1),
              pct(segment_known_[k] > 0, segment_correct_[k], segment_known_[k]));
    l.Set("truth_correct_by_segment_pct", vote ? seg : Json());
    l.Set("truth_contact_points",
          vote ? Json(static_cast<double>(v.contact_points)) : Json());
    l.Set("truth_contact_correct_pct", pct(vote, v.contact_correct, v.contact_points));
    l.Set("truth_contact_incompatible_pct",
          pct(vote, v.contact_incompatible, v.contact_points));
    l.Set("truth_previous_correct_pct", pct(previous, p.correct, p.known));
    l.Set("truth_previous_contact_correct_pct",
          pct(previous, p.contact_correct, p.contact_points));
    l.Set("truth_previous_contact_incompatible_pct",
          pct(previous, p.contact_incompatible, p.contact_points));
    // The single-camera votes for a non-adjacent segment, and the shares of
    // them inherited from the previous blob's labels or spilled across parts.
    const VoteSums& vs = vote_sources_;
    const bool wrong = vs.incompatible > 0;
    l.Set("truth_votes_incompatible_pct", pct(vs.votes > 0, vs.incompatible, vs.votes));
    l.Set("truth_votes_inherited_pct", pct(wrong, vs.inherited, vs.incompatible));
    l.Set("truth_votes_spilled_pct", pct(wrong, vs.spilled, vs.incompatible));
    j.Set("labels", l);
  } else {
    j.Set("labels", Json());
  }
  // Per landmark, over the frame sets that sought landmarks; null where
  // nothing was sought. Secondary rings against their truth joints, primaries
  // on their own limb end (null without truth).
  if (AnyLandmarkSought()) {
    Json lj = Json::Object();
    for (int l = 0; l < kRecordPrimaries + kRecordSecondaries; ++l) {
      const LandmarkSums& sum = landmark_sums_[l];
      Json e = Json::Object();
      e.Set("sought", sum.sought);
      e.Set("used_pct", Json::NumberOrNull(Pct(sum.used, sum.sought)));
      if (l < kRecordPrimaries) {
        e.Set("on_truth_pct", sum.truth_known > 0
                                  ? Json::NumberOrNull(Pct(sum.on_truth, sum.truth_known))
                                  : Json());
      } else {
        e.Set("gated_pct", Json::NumberOrNull(Pct(sum.gated, sum.sought)));
        e.Set("truth_m", header_.has_truth ? StatsJson(sum.used_truth_m) : Json());
        e.Set("gated_truth_m", header_.has_truth ? StatsJson(sum.gated_truth_m) : Json());
      }
      lj.Set(LandmarkName(l), e);
    }
    j.Set("landmarks", lj);
  } else {
    j.Set("landmarks", Json());
  }
  return j.Dump(2) + "\n";
}

std::string ResultsWriter::TerminalTable() const {
  std::ostringstream s;
  char line[256];
  for (const auto& name : subject_order_) {
    const SubjectStats& st = subjects_.at(name);
    s << "subject " << name << ": " << st.frame_sets_with_posture << " frame sets with posture\n";
    std::snprintf(line, sizeof(line), "  %-10s %9s %9s %9s %9s %6s %11s\n", "joint", "median_m",
                  "mean_m", "std_m", "p90_m", "n", "truth_med_m");
    s << line;
    auto row = [&](const char* joint, const JointStats& js) {
      std::snprintf(line, sizeof(line), "  %-10s %9.3f %9.3f %9.3f %9.3f %6lld %11s\n", joint,
                    js.vicon.Quantile(0.5), js.vicon.mean(), js.vicon.std(),
                    js.vicon.Quantile(0.9), static_cast<long long>(js.vicon.count()),
                    header_.has_truth ? F6(js.truth.Quantile(0.5)).c_str() : "-");
      s << line;
    };
    for (int j = 0; j < kNumJoints; ++j) row(JointName(j), st.joints[j]);
    row("All", st.all);
  }
  std::snprintf(line, sizeof(line),
                "overall: median %.3f +- %.3f m against Vicon (paper: %.3f +- %.3f m)",
                overall_.vicon.Quantile(0.5), overall_.vicon.std(), kPaperMedianErrorM,
                kPaperStdErrorM);
  s << line;
  if (header_.has_truth) {
    std::snprintf(line, sizeof(line), "; %.3f m against truth", overall_.truth.Quantile(0.5));
    s << line;
  }
  s << '\n';
  return s.str();
}

std::string ResultsWriter::ReportMd(double wall_seconds) const {
  std::ostringstream s;
  char line[512];
  s << "# mkpose results: " << header_.sequence_name << "\n\n";
  s << "Sequence `" << header_.sequence_path << "` (" << header_.kind << "), " << frame_sets_
    << " frame sets, " << with_posture_ << " with a posture; " << initialisation_
    << " initialisation, " << not_initialised_ << " not initialised, " << no_human_
    << " without a human, " << fit_failed_ << " failed fits, " << lost_ << " lost.\n\n";
  if (header_.has_vicon && vicon_not_evaluated_ > 0)
    s << "Not evaluated against the Vicon (outside its span, or the joint missing): "
      << frame_sets_without_vicon_ << " of the frame sets with a posture, "
      << vicon_not_evaluated_ << " joint samples.\n\n";
  s << "## Headline, beside the paper (sec. 3)\n\n| figure | mkpose | paper |\n|---|---|---|\n";
  std::snprintf(line, sizeof(line), "| median joint error vs Vicon (m) | %.3f +- %.3f | %.3f +- %.3f |\n",
                overall_.vicon.Quantile(0.5), overall_.vicon.std(), kPaperMedianErrorM,
                kPaperStdErrorM);
  s << line;
  if (header_.has_truth) {
    std::snprintf(line, sizeof(line), "| median joint error vs truth centres (m) | %.3f +- %.3f | - |\n",
                  overall_.truth.Quantile(0.5), overall_.truth.std());
    s << line;
  }
  std::snprintf(line, sizeof(line), "| compute latency per frame set (ms, median) | %.1f | %.2f (cumulative) |\n",
                total_ms_.Quantile(0.5), kPaperLatencyMs);
  s << line;
  std::snprintf(line, sizeof(line), "| rate (frame sets/s) | %.2f | %.2f |\n",
                wall_seconds > 0 ? frame_sets_ / wall_seconds : 0.0, kPaperRateHz);
  s << line;
  if (graph_rows_ > 0) {
    std::snprintf(line, sizeof(line), "| fewer edges, refined vs naive (%%) | %.1f | ~%.0f |\n",
                  Pct(naive_sum_ - refined_sum_, naive_sum_), kPaperFewerEdgesPct);
    s << line;
    if (truth_graph_rows_ > 0) {
      std::snprintf(line, sizeof(line), "| invalid edges, naive -> refined (%%) | %.2f -> %.2f | ~%.0f fewer |\n",
                    Pct(invalid_naive_sum_, naive_sum_), Pct(invalid_refined_sum_, refined_sum_),
                    kPaperInvalidPct);
      s << line;
      std::snprintf(line, sizeof(line), "| invalid edges kept, refined of naive (%%) | %.1f | - |\n",
                    Pct(invalid_refined_sum_, invalid_naive_sum_));
      s << line;
      std::snprintf(line, sizeof(line), "| valid edges kept (%%) | %.1f | - |\n",
                    Pct(valid_refined_sum_, valid_naive_sum_));
      s << line;
    }
  }
  if (label_points_ > 0) {
    std::snprintf(line, sizeof(line), "| unambiguous MVS labels (%%) | %.1f | ~%.0f |\n",
                  Pct(unambiguous_, label_points_), kPaperUnambiguousPct);
    s << line;
    std::snprintf(line, sizeof(line), "| tie MVS labels (%%) | %.1f | ~%.0f |\n", Pct(tie_, label_points_),
                  kPaperTiePct);
    s << line;
    // Against the truth labels: the vote's, then the previous blob's it
    // started from (rows only where there were truth labels).
    auto truth_rows = [&](const char* title, const char* contact_title,
                          const TruthSums& t) {
      if (t.known <= 0) return;
      std::snprintf(line, sizeof(line), "| %s (%%) | %.1f | - |\n", title,
                    Pct(t.correct, t.known));
      s << line;
      if (t.contact_points <= 0) return;
      std::snprintf(line, sizeof(line), "| %s (%%) | %.1f / %.1f | - |\n", contact_title,
                    Pct(t.contact_correct, t.contact_points),
                    Pct(t.contact_incompatible, t.contact_points));
      s << line;
    };
    truth_rows("MVS labels matching the truth",
               "at the contacts: right / non-adjacent segment", vote_truth_);
    truth_rows("previous blob's labels matching the truth, before the vote",
               "at its contacts: right / non-adjacent segment", previous_truth_);
    const VoteSums& vs = vote_sources_;
    if (vs.incompatible > 0) {
      std::snprintf(line, sizeof(line),
                    "| camera votes for a non-adjacent segment (%%): inherited / spilled "
                    "(%% of them) | %.2f: %.1f / %.1f | - |\n",
                    Pct(vs.incompatible, vs.votes), Pct(vs.inherited, vs.incompatible),
                    Pct(vs.spilled, vs.incompatible));
      s << line;
    }
  }
  if (!header_.mvs_available) {
    s << "\nMulti-view voting is not available for this kind of sequence (" << header_.kind
      << ": no images for optical flow); the naive graph was used throughout, so the graph "
         "and label tables are absent.\n";
  } else if (!header_.mvs_enabled) {
    s << "\nMulti-view voting was off (`mvs.enabled=false`): the naive graph was used "
         "throughout; no graph or label tables.\n";
  }
  if (vote_truth_.known > 0) {
    // Where the vote goes wrong: a self-contact shows as the touching parts'
    // low figures (docs/RESULTS.md).
    s << "\n## MVS labels against the truth, by segment\n\n"
         "| segment | points (truth) | labelled with it (%) |\n|---|---|---|\n";
    for (int k = 0; k < kNumSegments; ++k) {
      if (segment_known_[k] == 0) continue;
      std::snprintf(line, sizeof(line), "| %s | %lld | %.1f |\n", SegmentName(k + 1),
                    static_cast<long long>(segment_known_[k]),
                    Pct(segment_correct_[k], segment_known_[k]));
      s << line;
    }
  }
  // Which self-contacts the refinement cuts and which it does not (the table
  // `mkpose report` shows from summary.json, without its own title here).
  if (ReportTable c = ContactTable(GraphBlock()); !c.rows.empty()) {
    c.title.clear();
    s << "\n## Invalid edges by contact (sec. 2.2)\n\n" << RenderMarkdown(c);
  }
  if (AnyLandmarkSought()) {
    // How the landmark stage fares: a limb whose landmark is often missing,
    // gated or on the wrong part is where the fit has least to go on.
    s << "\n## Landmarks (sec. 2)\n\n"
         "| landmark | used (%) | gated (%) | used ring to truth joint, median / p90 (m) "
         "| "
         "gated ring to truth joint, median (m) | on its limb end (%) |\n"
         "|---|---|---|---|---|---|\n";
    auto num = [&](double v, const char* fmt) {
      if (!std::isfinite(v)) return std::string("-");
      char b[64];
      std::snprintf(b, sizeof(b), fmt, v);
      return std::string(b);
    };
    for (int l = 0; l < kRecordPrimaries + kRecordSecondaries; ++l) {
      const LandmarkSums& sum = landmark_sums_[l];
      const bool primary = l < kRecordPrimaries;
      const StreamingStats& u = sum.used_truth_m;
      const StreamingStats& g = sum.gated_truth_m;
      s << "| " << LandmarkName(l) << " | " << num(Pct(sum.used, sum.sought), "%.1f")
        << " | " << (primary ? "-" : num(Pct(sum.gated, sum.sought), "%.1f")) << " | "
        << (u.count()
                ? num(u.Quantile(0.5), "%.3f") + " / " + num(u.Quantile(0.9), "%.3f")
                : "-")
        << " | " << (g.count() ? num(g.Quantile(0.5), "%.3f") : "-") << " | "
        << (primary && sum.truth_known > 0
                ? num(Pct(sum.on_truth, sum.truth_known), "%.1f")
                : "-")
        << " |\n";
    }
  }
  s << "\n## Per joint (m)\n\n```\n" << TerminalTable() << "```\n";
  s << "\n## Latency per stage (ms)\n\n```\n" << LatencyCsv() << "```\n";
  return s.str();
}

void ResultsWriter::WriteSegmentRows(int64_t frame_set, const SubjectRecord& s) {
  const bool previous = s.previous_truth.scored();
  const SegmentTruth& v = s.vote_segments;
  const SegmentTruth& p = s.previous_segments;
  for (int k = 0; k < kNumSegments; ++k) {
    const bool any = v.known[k] > 0 || v.labelled[k] > 0 ||
                     (previous && (p.known[k] > 0 || p.labelled[k] > 0));
    if (!any) continue;
    segments_ << frame_set << ',' << s.subject << ',' << SegmentName(k + 1) << ','
              << v.known[k] << ',' << v.labelled[k] << ',' << v.correct[k] << ','
              << F6(v.offset_m[k]);
    if (previous)
      segments_ << ',' << p.known[k] << ',' << p.labelled[k] << ',' << p.correct[k] << ','
                << F6(p.offset_m[k]);
    else
      segments_ << ",,,,";
    segments_ << '\n';
  }
}

std::string ResultsWriter::Finish(double wall_seconds) {
  CloseChecked(frames_, partial_ / "frames.csv");
  CloseChecked(postures_, partial_ / "postures.csv");
  CloseChecked(graph_, partial_ / "graph.csv");
  CloseChecked(labels_, partial_ / "labels.csv");
  CloseChecked(segments_, partial_ / "segments.csv");
  CloseChecked(landmarks_, partial_ / "landmarks.csv");
  WriteText(partial_ / "joints.csv", JointsCsv());
  WriteText(partial_ / "latency.csv", LatencyCsv());
  WriteText(partial_ / "report.md", ReportMd(wall_seconds));
  WriteText(partial_ / "summary.json", SummaryJson(wall_seconds));
  std::error_code ec;
  if (fs::exists(dir_)) fs::remove_all(dir_, ec);
  fs::rename(partial_, dir_, ec);
  if (ec) throw InputError(dir_, "cannot be created from " + partial_.string() + ": " + ec.message());
  finished_ = true;
  return TerminalTable();
}

}  // namespace mkpose
