// The results writer when the disk refuses its rows: a file size limit
// (RLIMIT_FSIZE, with SIGXFSZ ignored, so write(2) fails with EFBIG as on a
// full disk) makes a chosen file fail, and the run must stop naming that file
// and leave no results folder, never finish with a short table.
#include "mkpose/eval/results_writer.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "mkpose/eval/json.h"
#include "mkpose/util/error.h"
#include "results_fixture.h"

namespace mkpose::testing {
namespace {

namespace fs = std::filesystem;

// Sets the soft file size limit for its lifetime (SIGXFSZ ignored meanwhile).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = saved_;
    limited.rlim_cur = bytes;
    EXPECT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = SIG_DFL;
};

ResultsHeader EightSubjects() {
  ResultsHeader h;
  h.sequence_path = "/data/sequences/crowd";
  h.sequence_name = "crowd";
  for (int s = 0; s < 8; ++s) h.subjects.push_back("Worker" + std::to_string(s + 1));
  return h;
}

// One frame set of eight subjects with MVS labelling statistics scored
// against the truth and nothing else: segments.csv gets fifteen rows per
// subject, frames.csv and labels.csv one, graph.csv none.
FrameRecord LabelsOnly(int frame_set) {
  FrameRecord r;
  r.frame_set = frame_set;
  r.views = 4;
  for (int s = 0; s < 8; ++s) {
    SubjectRecord sr;
    sr.subject = "Worker" + std::to_string(s + 1);
    sr.subject_index = s;
    sr.status = "tracked";
    sr.label_points = 1000 + s;
    sr.unambiguous = 610;
    sr.tie = 130;
    sr.fallback_3d = 100;
    sr.unlabelled = 160 + s;
    sr.vote_truth = {1000, 900, 50, 40, 5};
    for (int k = 0; k < kNumSegments; ++k) {
      sr.vote_segments.known[k] = sr.vote_segments.labelled[k] = 60 + k;
      sr.vote_segments.correct[k] = 50 + k;
      sr.vote_segments.offset_m[k] = 0.0123456 * (k + 1);
    }
    r.subjects.push_back(sr);
  }
  return r;
}

std::string ReadFileText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in),
                     std::istreambuf_iterator<char>());
}

constexpr int kFrameSets = 200;

// Writes kFrameSets frame sets to `dir`, counting in *added the frame sets
// Add() took; returns the size of the folder's largest file other than
// segments.csv, and segments.csv's in *segments.
uintmax_t Write(const fs::path& dir, int* added, uintmax_t* segments) {
  ResultsWriter writer(dir, EightSubjects());
  for (*added = 0; *added < kFrameSets; ++*added) writer.Add(LabelsOnly(*added));
  writer.Finish(1.0);
  uintmax_t largest = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename() == "segments.csv")
      *segments = e.file_size();
    else
      largest = std::max(largest, e.file_size());
  }
  return largest;
}

TEST(ResultsWriter, ARowFileTheDiskRefusesStopsTheRunNamingIt) {
  const fs::path root = ScratchDir("results_writer_full");
  int added = 0;
  uintmax_t segments = 0;
  const uintmax_t others = Write(root / "unlimited", &added, &segments);
  // The limit lets every other file through whole, and not segments.csv.
  ASSERT_GT(segments, 2 * others) << "segments.csv must outgrow the other files";
  const uintmax_t limit = others + 1;

  const fs::path dir = root / "limited";
  std::string error;
  {
    FileSizeLimit cap(limit);
    try {
      uintmax_t unused = 0;
      Write(dir, &added, &unused);
    } catch (const InputError& e) {
      error = e.what();
    }
  }
  EXPECT_NE(error.find("segments.csv: could not be written"), std::string::npos) << error;
  // At the row that failed, not after the whole sequence: about halfway.
  EXPECT_LT(added, kFrameSets * 3 / 4);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
}

TEST(ResultsWriter, RowsLostOnTheLastFlushAreAnErrorToo) {
  const fs::path root = ScratchDir("results_writer_flush");
  const fs::path dir = root / "run";
  std::string error;
  {
    ResultsWriter writer(dir, EightSubjects());
    // The headers are still in the streams' buffers: with no byte allowed
    // the first failure is the close that flushes frames.csv.
    FileSizeLimit cap(0);
    writer.Add(LabelsOnly(0));
    try {
      writer.Finish(1.0);
    } catch (const InputError& e) {
      error = e.what();
    }
  }
  EXPECT_NE(error.find("frames.csv: could not be written"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
}

// --out may name parents that do not exist: they are made, and a run that
// fails takes them away again with DIR.partial/, also when the failure is in
// the constructor's own files (config.yml, with no byte allowed).
TEST(ResultsWriter, AFailedRunLeavesNoParentsItMade) {
  const fs::path root = ScratchDir("results_writer_parents");
  fs::create_directories(root / "kept");
  std::ofstream(root / "kept" / "mine.txt") << "mine";
  {
    ResultsWriter writer(root / "a" / "b" / "run", EightSubjects());
    EXPECT_TRUE(fs::is_directory(root / "a" / "b" / "run.partial"));
    writer.Add(LabelsOnly(0));
  }  // destroyed without Finish()
  EXPECT_FALSE(fs::exists(root / "a"));
  { ResultsWriter writer(root / "kept" / "c" / "run", EightSubjects()); }
  EXPECT_FALSE(fs::exists(root / "kept" / "c"));
  EXPECT_TRUE(fs::exists(root / "kept" / "mine.txt"));  // a parent that was there stays
  std::string error;
  {
    FileSizeLimit cap(0);
    try {
      ResultsWriter writer(root / "d" / "run", EightSubjects());
    } catch (const InputError& e) {
      error = e.what();
    }
  }
  EXPECT_NE(error.find("config.yml: could not be written"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(root / "d"));
  {
    ResultsWriter writer(root / "e" / "run", EightSubjects());
    writer.Finish(1.0);
  }
  EXPECT_TRUE(fs::exists(root / "e" / "run" / "summary.json"));  // kept when it succeeds
}

// FORMAT.md: "The Vicon need not cover every frame set: one outside its
// span, or whose joint is missing, is not evaluated for that joint, and is
// counted." Four frame sets: one evaluated whole, one missing two joints, one
// outside the span (no joint), one without a posture (not counted).
TEST(ResultsWriter, CountsWhatTheViconDidNotEvaluate) {
  const fs::path dir = ScratchDir("results_writer_vicon") / "run";
  ResultsHeader h;
  h.sequence_name = "partial_vicon";
  h.subjects = {"Worker1"};
  h.mvs_enabled = false;
  {
    ResultsWriter writer(dir, h);
    for (int f = 0; f < 4; ++f) {
      FrameRecord r;
      r.frame_set = f;
      SubjectRecord s;
      s.subject = "Worker1";
      s.subject_index = 0;
      s.status = f == 3 ? "lost" : "tracked";
      s.counted = f != 3;
      if (f < 2) s.error_vicon_m.fill(0.05);
      if (f == 1) s.error_vicon_m[kJLHand] = s.error_vicon_m[kJRFoot] = NAN;
      r.subjects.push_back(s);
      writer.Add(r);
    }
    writer.Finish(1.0);
  }
  const Json summary = ReadJsonFile(dir / "summary.json");
  EXPECT_EQ(summary["vicon_not_evaluated"]["frame_sets"].AsNumber(), 1);
  EXPECT_EQ(summary["vicon_not_evaluated"]["joint_samples"].AsNumber(), 2 + kNumJoints);
  EXPECT_EQ(
      summary["subjects"]["Worker1"]["vicon_not_evaluated_joint_samples"].AsNumber(),
      2 + kNumJoints);
  EXPECT_EQ(summary["error_vicon_m"]["n"].AsNumber(), 2 * kNumJoints - 2);
  EXPECT_NE(ReadFileText(dir / "report.md")
                .find("Not evaluated against the Vicon (outside its span, or the joint "
                      "missing): 1 of the frame sets with a posture, 22 joint samples."),
            std::string::npos);
}

}  // namespace
}  // namespace mkpose::testing
