// Writes a results folder (docs/RESULTS.md) while the sequence streams by:
// frames.csv, postures.csv, graph.csv, labels.csv and landmarks.csv a row at a time;
// joints.csv, latency.csv, summary.json and report.md at the end from streaming
// statistics, so memory does not grow with the sequence. Everything goes to
// DIR.partial/, renamed to DIR/ by Finish(); a writer destroyed without
// Finish() removes the partial folder. A file the disk refuses (full, or over
// a file size limit) throws InputError naming it: from the Add() whose rows
// failed, or from Finish() when the last buffered rows fail to flush.
#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mkpose/eval/json.h"
#include "mkpose/pipeline/records.h"
#include "mkpose/util/stats.h"

namespace mkpose {

struct ResultsHeader {
  std::string sequence_path;
  std::string sequence_name;
  std::vector<std::string> subjects;  // Vicon subjects, in index order
  bool has_vicon = true;
  bool has_truth = false;
  bool mvs_enabled = true;
  bool mvs_available = true;  // false for foreground-only sequences
  std::string kind = "raw";   // "raw" or "foreground"
  int threads = 1;
  std::string until = "all";
  std::string options_yaml;   // OptionRegistry::ToYaml()
};

class ResultsWriter {
 public:
  // Throws InputError when DIR exists and is not empty, or cannot be created.
  // Parents of DIR that do not exist are made (and removed if the run fails).
  ResultsWriter(const std::filesystem::path& dir, const ResultsHeader& header,
                bool overwrite = false);
  ~ResultsWriter();
  void Add(const FrameRecord& record);
  // Foreground-only sequences: points with non-finite coordinates skipped while
  // reading (warned about, and counted in summary.json).
  void CountDroppedPoints(int64_t n) { dropped_points_ += n; }
  // Writes the end-of-run files and renames DIR.partial to DIR. Returns the
  // per-joint table as printed to the terminal.
  std::string Finish(double wall_seconds);

  const std::filesystem::path& dir() const { return dir_; }

 private:
  struct JointStats {
    StreamingStats vicon, truth;
  };
  struct SubjectStats {
    std::array<JointStats, kNumJoints> joints;
    JointStats all;
    int64_t frame_sets_with_posture = 0;
    int64_t vicon_not_evaluated =
        0;  // joint samples of its postures without a Vicon value
  };
  SubjectStats& Subject(const std::string& name);
  // The constructor's files (config.yml, the row files' headers).
  void OpenFiles();
  // A run that did not finish: DIR.partial/ and the parents made for it go.
  void RemovePartial();
  // segments.csv's rows of one scored subject record (segments.csv is open
  // whenever labels.csv is).
  void WriteSegmentRows(int64_t frame_set, const SubjectRecord& s);
  std::string ConfigYaml() const;
  std::string JointsCsv() const;
  std::string LatencyCsv() const;
  std::string SummaryJson(double wall_seconds) const;
  std::string ReportMd(double wall_seconds) const;
  std::string TerminalTable() const;

  std::filesystem::path dir_, partial_;
  std::filesystem::path created_parents_;  // the highest parent of DIR made, or empty
  ResultsHeader header_;
  std::ofstream frames_, postures_, graph_, labels_, segments_, landmarks_;
  bool finished_ = false;
  std::vector<std::string> subject_order_;
  std::map<std::string, SubjectStats> subjects_;
  JointStats overall_;
  // Compute times: 0.05 ms bins up to 5 s.
  std::array<StreamingStats, kNumStages> stage_ms_ = MakeStageStats();
  StreamingStats total_ms_{5000.0, 0.05};
  static std::array<StreamingStats, kNumStages> MakeStageStats();
  int64_t frame_sets_ = 0, with_posture_ = 0, no_human_ = 0, not_initialised_ = 0,
          initialisation_ = 0, fit_failed_ = 0, lost_ = 0;
  // FORMAT.md: a frame set outside the Vicon's span, or a joint it misses, is
  // not evaluated and is counted: the frame sets with a posture and no Vicon
  // value at all, and the joint samples without one.
  int64_t frame_sets_without_vicon_ = 0, vicon_not_evaluated_ = 0;
  // Graph and label sums over subject rows.
  int64_t graph_rows_ = 0, naive_sum_ = 0, refined_sum_ = 0, invalid_naive_sum_ = 0,
          invalid_refined_sum_ = 0, valid_naive_sum_ = 0, valid_refined_sum_ = 0,
          truth_graph_rows_ = 0, rejected_sum_[3] = {0, 0, 0}, contact_removed_sum_ = 0;
  ContactCounts contact_naive_sum_{}, contact_refined_sum_{};  // invalid edges by contact
  // summary.json's graph block (null when no graph was scored).
  Json GraphBlock() const;
  int64_t dropped_points_ = 0;
  int64_t label_points_ = 0, unambiguous_ = 0, tie_ = 0, fallback_ = 0, unlabelled_ = 0;
  // Against the truth labels, over the rows that were scored: the vote's
  // labels (and per segment), the previous blob's before the vote.
  struct TruthSums {
    int64_t known = 0, correct = 0, contact_points = 0, contact_correct = 0,
            contact_incompatible = 0;
    void Add(const LabelTruth& t);
  };
  TruthSums vote_truth_, previous_truth_;
  // The vote's single-camera votes against the truth, over the scored rows.
  struct VoteSums {
    int64_t votes = 0, incompatible = 0, inherited = 0, spilled = 0;
    void Add(const VoteTruth& t);
  };
  VoteSums vote_sources_;
  std::array<int64_t, kNumSegments> segment_known_{}, segment_correct_{};
  // Per landmark (primaries then secondaries), over the frame sets that
  // sought them: how often used / gated, the rings' distances to their truth
  // joints (used and gated apart), the used primaries on their own limb end.
  struct LandmarkSums {
    int64_t sought = 0, used = 0, gated = 0, truth_known = 0, on_truth = 0;
    // A ring is on the body: 2 m bounds it (a farther one counts in the last
    // bin), at 0.1 mm, in 80 kB each instead of the default range's 400 kB.
    StreamingStats used_truth_m{2.0, 1e-4}, gated_truth_m{2.0, 1e-4};
  };
  std::array<LandmarkSums, kRecordPrimaries + kRecordSecondaries> landmark_sums_;
  bool AnyLandmarkSought() const;  // in any frame set: the block and table exist
};

}  // namespace mkpose
