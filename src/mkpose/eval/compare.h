// Comparing two results folders (`mkpose compare BASELINE CANDIDATE`): every
// headline figure of summary.json and every per-joint figure of joints.csv,
// side by side with its delta and a verdict against its tolerance. A figure
// that is worse beyond its tolerance is a regression (exit 1); timings are
// informational unless a tolerance is given for them explicitly.
//
// Comparing two sets of runs (folders of results folders, paired by
// sub-folder name, e.g. one run per seed): each pair is compared as above,
// and a figure is worse (or better) when its pairs say so beyond chance, by a
// two-sided exact sign test over the pairs that are better or worse.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mkpose/eval/results_io.h"

namespace mkpose {

class OptionRegistry;

// What a figure measures decides its default tolerance.
enum class FigureKind {
  kError,    // metres; absolute tolerance
  kCount,    // frame sets, edges, frames; relative tolerance
  kPercent,  // 0..100; relative tolerance
  kTiming,   // ms, fps; informational by default
};
enum class Direction { kLower, kHigher, kNone };  // which way is better
// kUnsure (sets of runs only): some pairs are better or worse beyond their
// tolerance, but not unevenly enough for the sign test at CompareOptions::alpha.
enum class Verdict { kBetter, kSame, kWorse, kChanged, kMissing, kInfo, kUnsure };

const char* VerdictName(Verdict v);  // "better", "same", "worse", ...

// The direction in which a figure (a summary.json dotted path or a joints.csv
// "<subject>.<joint>.<column>") gets better, and its kind; false when unknown.
bool FigureTraits(const std::string& name, FigureKind* kind, Direction* direction);

struct CompareOptions {
  // Default absolute tolerance of errors in metres (sec. 3 reports cm-level
  // differences; 5 mm is well below the paper's 8.2 cm spread).
  double error_tolerance_m = 0.005;
  // Default relative tolerance of counts and percentages (0.10 = 10 %).
  double relative_tolerance = 0.10;
  // Explicit tolerances, "key=value": key is a figure name, a glob with '*'
  // ("*.median_m"), or a class (errors, counts, percentages, timings); value is
  // absolute ("0.01"), relative ("10%") or "info" (never a regression).
  std::vector<std::string> tolerances;
  // Option names (globs allowed) that are expected to differ between the runs;
  // any other difference in config.yml is a warning.
  std::vector<std::string> expected_option_differences;
  // Sets of runs: the sign test's level. A figure is better or worse when the
  // two-sided p of its better and worse pairs is below this.
  double alpha = 0.05;

  bool Check(std::string* why) const;
  void Register(OptionRegistry* r, const std::string& prefix);
};

struct FigureComparison {
  std::string name;  // "error_vicon_m.median", "Worker1.Head.median_m"
  bool per_joint = false;
  FigureKind kind = FigureKind::kError;
  Direction direction = Direction::kLower;
  double baseline = 0, candidate = 0, delta = 0;  // NaN where not evaluated
  double tolerance = 0;        // absolute, after a relative one is applied
  std::string tolerance_text;  // "0.005", "10%", "info"
  bool informational = false;
  Verdict verdict = Verdict::kSame;
  bool regression = false;
};

struct CompareResult {
  std::vector<FigureComparison> figures;
  std::vector<std::string> warnings;
  int better = 0, same = 0, worse = 0, other = 0;
  bool regression = false;
};

// Throws OptionError on a bad tolerance (unknown key: lists the valid ones).
CompareResult CompareResults(const ResultsFolder& baseline,
                             const ResultsFolder& candidate,
                             const CompareOptions& options);

// A fixed-width text table (stdout of `mkpose compare`), then the warnings
// and a one-line verdict.
std::string FormatCompareText(const CompareResult& result,
                              const std::string& baseline_label,
                              const std::string& candidate_label);
// A markdown table for report.md: | figure | baseline | candidate | delta | verdict |;
// `headline_only` leaves out the per-joint rows except each subject's All row.
std::string FormatCompareMarkdown(const CompareResult& result,
                                  const std::string& baseline_label,
                                  const std::string& candidate_label, bool headline_only);

// Two-sided exact sign test: the probability, with no difference, of a split
// of `better` against `worse` pairs at least this uneven (1 when both are 0).
double SignTestP(int better, int worse);

// The smallest number of pairs at which a split of all pairs one way can
// reach p < alpha (6 at 0.05).
int MinPairsForSignificance(double alpha);

struct SetFigureComparison {
  std::string name;
  bool per_joint = false;
  FigureKind kind = FigureKind::kError;
  Direction direction = Direction::kLower;
  int pairs = 0;  // pairs in which both runs evaluate it
  double baseline_mean = 0, candidate_mean = 0, delta_mean = 0;  // over those pairs
  int better = 0, same = 0, worse = 0, changed = 0;              // per-pair verdicts
  int missing = 0;  // pairs in which one run only evaluates it
  std::string tolerance_text;
  bool informational = false;
  double p = 1;  // SignTestP(better, worse)
  Verdict verdict = Verdict::kSame;
  bool regression = false;
  // Each pair's comparison of this figure, in pair order, and the pair's name
  // (pairs that evaluate it in neither run are left out).
  std::vector<FigureComparison> each;
  std::vector<std::string> each_pair;
};

struct SetCompareResult {
  std::vector<std::string> pairs;  // the paired sub-folder names, sorted
  std::vector<SetFigureComparison> figures;
  std::vector<std::string> warnings;
  int better = 0, same = 0, worse = 0, other = 0;
  bool regression = false;
};

// True when `dir` is a set of runs: it has no summary.json of its own and at
// least one sub-folder that has one; or it is a sweep point run on several
// sequences, DIR/points/<id> (no such folder, but DIR/points/<id>-s<k> are
// results folders: its runs are named s<k>).
bool IsResultsSet(const std::filesystem::path& dir);

// Pairs the sets' results folders by run name and compares each pair
// with CompareResults. Throws InputError when a run has no partner in the
// other set (naming it) or a set holds no run, and what ReadResultsFolder
// throws for an incomplete run.
SetCompareResult CompareResultSets(const std::filesystem::path& baseline,
                                   const std::filesystem::path& candidate,
                                   const CompareOptions& options);

std::string FormatSetCompareText(const SetCompareResult& result,
                                 const std::string& baseline_label,
                                 const std::string& candidate_label);
// Pair by pair, the figures whose names match one of `globs` (GlobMatch):
// what `mkpose compare --show` prints. OptionError when a glob matches none.
std::string FormatSetFigurePairs(const SetCompareResult& result,
                                 const std::vector<std::string>& globs,
                                 const std::string& baseline_label,
                                 const std::string& candidate_label);
// The set table in markdown: figure, the two means, delta, pairs +/=/-, p, verdict.
std::string FormatSetCompareMarkdown(const SetCompareResult& result,
                                     const std::string& baseline_label,
                                     const std::string& candidate_label,
                                     bool headline_only);

// Simple glob: '*' matches any run of characters (dots included).
bool GlobMatch(const std::string& pattern, const std::string& text);

}  // namespace mkpose
