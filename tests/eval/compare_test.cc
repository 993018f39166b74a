#include "mkpose/eval/compare.h"

#include <gtest/gtest.h>

#include "mkpose/eval/sweep.h"
#include "mkpose/util/error.h"
#include "results_fixture.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace {

using testing::FixtureSpec;
using testing::ScratchDir;
using testing::WriteFixtureResults;

const FigureComparison& Find(const CompareResult& r, const std::string& name) {
  for (const auto& f : r.figures)
    if (f.name == name) return f;
  static FigureComparison none;
  ADD_FAILURE() << "no figure " << name;
  return none;
}

CompareResult CompareFixtures(const FixtureSpec& b, const FixtureSpec& c,
                              const CompareOptions& o = {}) {
  fs::path root =
      ScratchDir(std::string("compare_") +
                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
  WriteFixtureResults(root / "base", b);
  WriteFixtureResults(root / "cand", c);
  return CompareResults(ReadResultsFolder(root / "base", ResultsNeed::kTables),
                        ReadResultsFolder(root / "cand", ResultsNeed::kTables), o);
}

TEST(Compare, IdenticalRunsAreTheSame) {
  CompareResult r = CompareFixtures(FixtureSpec(), FixtureSpec());
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(r.worse, 0);
  EXPECT_EQ(r.better, 0);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(Find(r, "error_vicon_m.median").verdict, Verdict::kSame);
  EXPECT_EQ(Find(r, "Worker1.Head.median_m").verdict, Verdict::kSame);
}

TEST(Compare, HigherErrorBeyondToleranceIsARegression) {
  FixtureSpec worse;
  worse.base_error_m = 0.140 + 0.012;  // 12 mm worse, tolerance 5 mm
  CompareResult r = CompareFixtures(FixtureSpec(), worse);
  EXPECT_TRUE(r.regression);
  const auto& f = Find(r, "error_vicon_m.median");
  EXPECT_EQ(f.verdict, Verdict::kWorse);
  EXPECT_NEAR(f.delta, 0.012, 1e-9);
  EXPECT_EQ(Find(r, "Worker1.LHand.median_m").verdict, Verdict::kWorse);
  std::string text = FormatCompareText(r, "base", "cand");
  EXPECT_NE(text.find("REGRESSION"), std::string::npos);
  EXPECT_NE(text.find("+0.012000"), std::string::npos) << text;
}

TEST(Compare, WithinToleranceIsTheSameAndLowerIsBetter) {
  FixtureSpec slightly;
  slightly.base_error_m = 0.140 + 0.004;  // within 5 mm
  CompareResult r = CompareFixtures(FixtureSpec(), slightly);
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(Find(r, "error_vicon_m.median").verdict, Verdict::kSame);

  FixtureSpec lower;
  lower.base_error_m = 0.120;
  r = CompareFixtures(FixtureSpec(), lower);
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(Find(r, "error_vicon_m.median").verdict, Verdict::kBetter);
  EXPECT_GT(r.better, 0);
}

TEST(Compare, ExplicitTolerancesOverrideDefaults) {
  FixtureSpec worse;
  worse.base_error_m = 0.152;
  CompareOptions o;
  o.tolerances = {"errors=0.02"};
  EXPECT_FALSE(CompareFixtures(FixtureSpec(), worse, o).regression);
  o.tolerances = {"errors=0.02", "error_vicon_m.median=0.001"};  // exact beats class
  CompareResult r = CompareFixtures(FixtureSpec(), worse, o);
  EXPECT_TRUE(r.regression);
  EXPECT_EQ(Find(r, "error_vicon_m.mean").verdict, Verdict::kSame);
  o.tolerances = {"*=info"};
  EXPECT_FALSE(CompareFixtures(FixtureSpec(), worse, o).regression);
}

TEST(Compare, CountsAndPercentagesUseRelativeTolerance) {
  FixtureSpec b;
  b.frame_sets_with_posture = 19;
  FixtureSpec c = b;
  c.frame_sets_with_posture = 18;  // -5 %, within 10 %
  EXPECT_EQ(Find(CompareFixtures(b, c), "frame_sets_with_posture").verdict,
            Verdict::kSame);
  c.frame_sets_with_posture = 15;  // -21 %
  EXPECT_EQ(Find(CompareFixtures(b, c), "frame_sets_with_posture").verdict,
            Verdict::kWorse);
  FixtureSpec more_invalid = b;
  more_invalid.invalid_refined_pct = 4.0;  // +33 % of 3 %
  CompareResult r = CompareFixtures(b, more_invalid);
  EXPECT_EQ(Find(r, "graph.invalid_refined_pct").verdict, Verdict::kWorse);
  EXPECT_TRUE(r.regression);
  FixtureSpec more_unambiguous = b;
  more_unambiguous.unambiguous_pct = 75;
  EXPECT_EQ(Find(CompareFixtures(b, more_unambiguous), "labels.unambiguous_pct").verdict,
            Verdict::kBetter);
}

// summary.json's landmarks block: a landmark found less often, given to the
// wrong part more often or whose ring lies farther from its truth joint is
// worse; how often a ring is gated only changed. A baseline without the
// block (made before it existed) only misses it; a candidate without it has
// stopped scoring its rings, which is a regression like any error figure
// that stops being evaluated.
TEST(Compare, LandmarkFiguresHaveDirections) {
  FixtureSpec b;
  b.landmark_used_pct = 100;
  FixtureSpec c = b;
  EXPECT_EQ(Find(CompareFixtures(b, c), "landmarks.LElbow.truth_m.median").verdict,
            Verdict::kSame);
  c.landmark_used_pct = 70;  // -30 %: beyond 10 %
  c.on_truth_pct = 60;
  c.ring_truth_m = 0.030;  // +15 mm: beyond 5 mm
  CompareResult r = CompareFixtures(b, c);
  EXPECT_TRUE(r.regression);
  EXPECT_EQ(Find(r, "landmarks.LHand.used_pct").verdict, Verdict::kWorse);
  EXPECT_EQ(Find(r, "landmarks.LHand.on_truth_pct").verdict, Verdict::kWorse);
  EXPECT_EQ(Find(r, "landmarks.LElbow.truth_m.median").verdict, Verdict::kWorse);
  EXPECT_EQ(Find(r, "landmarks.LElbow.truth_m.p90").verdict, Verdict::kWorse);
  EXPECT_EQ(Find(r, "landmarks.LElbow.gated_pct").verdict, Verdict::kChanged);
  // The other way round the same figures are better.
  CompareResult back = CompareFixtures(c, b);
  EXPECT_FALSE(back.regression);
  EXPECT_EQ(Find(back, "landmarks.LHand.used_pct").verdict, Verdict::kBetter);
  EXPECT_EQ(Find(back, "landmarks.LElbow.truth_m.median").verdict, Verdict::kBetter);
  FixtureSpec none;  // no landmarks block
  CompareResult older = CompareFixtures(none, b);
  EXPECT_EQ(Find(older, "landmarks.LHand.used_pct").verdict, Verdict::kMissing);
  EXPECT_FALSE(older.regression) << FormatCompareText(older, "base", "cand");
  CompareResult stopped = CompareFixtures(b, none);
  EXPECT_EQ(Find(stopped, "landmarks.LElbow.truth_m.median").verdict, Verdict::kMissing);
  EXPECT_TRUE(stopped.regression);
}

TEST(Compare, TimingsAreInformationalUnlessAsked) {
  FixtureSpec slow;
  slow.fps = 2.0;
  slow.latency_median_ms = 2000;
  CompareResult r = CompareFixtures(FixtureSpec(), slow);
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(Find(r, "fps").verdict, Verdict::kInfo);
  CompareOptions o;
  o.tolerances = {"timings=10%"};
  r = CompareFixtures(FixtureSpec(), slow, o);
  EXPECT_TRUE(r.regression);
  EXPECT_EQ(Find(r, "latency_ms.median").verdict, Verdict::kWorse);
  EXPECT_EQ(Find(r, "fps").verdict, Verdict::kWorse);
}

TEST(Compare, WarnsWhenSequencesOrOptionsDiffer) {
  FixtureSpec c;
  c.sequence_name = "walk";
  c.options = {{"cloud.voxel.leaf_size_m", "0.05"}, {"mvs.enabled", "true"}};
  CompareResult r = CompareFixtures(FixtureSpec(), c);
  ASSERT_GE(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("different sequences"), std::string::npos);
  EXPECT_NE(r.warnings[1].find("cloud.voxel.leaf_size_m: 0.03 vs 0.05"),
            std::string::npos)
      << r.warnings[1];
  CompareOptions o;
  o.expected_option_differences = {"cloud.voxel.*"};
  c.sequence_name = "tpose";
  r = CompareFixtures(FixtureSpec(), c, o);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(Compare, MvsOffCandidateMissesGraphFiguresWithoutRegression) {
  FixtureSpec off;
  off.mvs = false;
  off.options = {{"cloud.voxel.leaf_size_m", "0.03"}, {"mvs.enabled", "false"}};
  CompareOptions o;
  o.expected_option_differences = {"mvs.enabled"};
  CompareResult r = CompareFixtures(FixtureSpec(), off, o);
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(Find(r, "graph.fewer_edges_pct").verdict, Verdict::kMissing);
  std::string md = FormatCompareMarkdown(r, "MVS on", "MVS off", true);
  EXPECT_NE(md.find("| figure | MVS on | MVS off | delta | verdict |"),
            std::string::npos);
  EXPECT_NE(md.find("| graph.fewer_edges_pct | 24.00 | - | - | missing |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("Worker1.Head."), std::string::npos);  // headline only
  EXPECT_NE(md.find("Worker1.All.median_m"), std::string::npos);
  // One warning names every figure that only the baseline has.
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("evaluated only in the baseline: graph.naive_edges_mean"),
            std::string::npos)
      << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("labels.unlabelled_pct"), std::string::npos);
}

TEST(Compare, BadTolerancesNameTheProblem) {
  CompareOptions o;
  o.tolerances = {"error_vicon_m.medain=0.01"};
  try {
    CompareFixtures(FixtureSpec(), FixtureSpec(), o);
    FAIL();
  } catch (const OptionError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("no such figure"), std::string::npos);
    EXPECT_NE(m.find("error_vicon_m.median"), std::string::npos);  // lists valid ones
  }
  o.tolerances = {"errors=abc"};
  EXPECT_THROW(CompareFixtures(FixtureSpec(), FixtureSpec(), o), OptionError);
  o.tolerances = {"errors"};
  EXPECT_THROW(CompareFixtures(FixtureSpec(), FixtureSpec(), o), OptionError);
  CompareOptions neg;
  neg.error_tolerance_m = -1;
  std::string why;
  EXPECT_FALSE(neg.Check(&why));
  EXPECT_EQ(why, "error_tolerance_m = -1 must be >= 0.0");
}

TEST(Compare, GlobMatch) {
  EXPECT_TRUE(GlobMatch("*.median_m", "Worker1.Head.median_m"));
  EXPECT_TRUE(GlobMatch("graph.*", "graph.fewer_edges_pct"));
  EXPECT_FALSE(GlobMatch("graph.*", "labels.tie_pct"));
  EXPECT_TRUE(GlobMatch("a*b*c", "aXXbYc"));
  EXPECT_FALSE(GlobMatch("a*b*c", "aXXbY"));
}

// Sets of runs: one baseline and one candidate results folder per "seed",
// the candidate's Vicon errors shifted by shift_m[k] in run k.
struct Sets {
  fs::path base, cand;
};
Sets WriteSets(const std::vector<double>& shift_m, const std::string& name) {
  const fs::path root = ScratchDir("compare_sets_" + name);
  Sets s{root / "base", root / "cand"};
  for (size_t k = 0; k < shift_m.size(); ++k) {
    const std::string run = "seed" + std::to_string(k + 1);
    FixtureSpec b, c;
    c.base_error_m = b.base_error_m + shift_m[k];
    WriteFixtureResults(s.base / run, b);
    WriteFixtureResults(s.cand / run, c);
  }
  return s;
}

const SetFigureComparison& FindSet(const SetCompareResult& r, const std::string& name) {
  for (const auto& f : r.figures)
    if (f.name == name) return f;
  static SetFigureComparison none;
  ADD_FAILURE() << "no figure " << name;
  return none;
}

TEST(CompareSets, SignTestIsTheExactBinomialTail) {
  EXPECT_DOUBLE_EQ(SignTestP(0, 0), 1.0);
  EXPECT_NEAR(SignTestP(5, 0), 2.0 / 32, 1e-12);
  EXPECT_NEAR(SignTestP(0, 6), 2.0 / 64, 1e-12);
  // 2 of 10 one way: 2 * (1 + 10 + 45) / 1024.
  EXPECT_NEAR(SignTestP(2, 8), 112.0 / 1024, 1e-12);
  EXPECT_NEAR(SignTestP(8, 2), 112.0 / 1024, 1e-12);
  EXPECT_DOUBLE_EQ(SignTestP(3, 3), 1.0);  // capped: the two tails overlap
  // Large n (logs): 1000 of 2000 is no evidence, 900 of 2000 overwhelming.
  EXPECT_DOUBLE_EQ(SignTestP(1000, 1000), 1.0);
  EXPECT_LT(SignTestP(900, 1100), 1e-5);
  EXPECT_GT(SignTestP(900, 1100), 0.0);
  EXPECT_EQ(MinPairsForSignificance(0.05), 6);
  EXPECT_EQ(MinPairsForSignificance(0.01), 8);
}

TEST(CompareSets, EveryPairWorseIsARegression) {
  const Sets s = WriteSets(std::vector<double>(7, 0.012), "all_worse");
  const SetCompareResult r = CompareResultSets(s.base, s.cand, CompareOptions());
  ASSERT_EQ(r.pairs.size(), 7u);
  const auto& f = FindSet(r, "error_vicon_m.median");
  EXPECT_EQ(f.pairs, 7);
  EXPECT_EQ(f.worse, 7);
  EXPECT_EQ(f.better, 0);
  EXPECT_NEAR(f.p, 2.0 / 128, 1e-12);
  EXPECT_NEAR(f.delta_mean, 0.012, 1e-9);
  EXPECT_EQ(f.verdict, Verdict::kWorse);
  EXPECT_TRUE(f.regression);
  EXPECT_TRUE(r.regression);
  EXPECT_EQ(FindSet(r, "frame_sets").verdict, Verdict::kSame);
  const std::string text = FormatSetCompareText(r, "base", "cand");
  EXPECT_NE(text.find("REGRESSION"), std::string::npos) << text;
  EXPECT_NE(text.find("0/0/7"), std::string::npos) << text;
}

TEST(CompareSets, AllBetterIsBetterAndASplitIsUnsure) {
  const Sets better = WriteSets(std::vector<double>(6, -0.012), "all_better");
  SetCompareResult r = CompareResultSets(better.base, better.cand, CompareOptions());
  EXPECT_EQ(FindSet(r, "error_vicon_m.median").verdict, Verdict::kBetter);
  EXPECT_FALSE(r.regression);
  // Four pairs worse and four better by the same amount: no direction.
  const Sets split =
      WriteSets({0.012, -0.012, 0.012, -0.012, 0.012, -0.012, 0.012, -0.012}, "split");
  r = CompareResultSets(split.base, split.cand, CompareOptions());
  const auto& f = FindSet(r, "error_vicon_m.median");
  EXPECT_EQ(f.better, 4);
  EXPECT_EQ(f.worse, 4);
  EXPECT_EQ(f.verdict, Verdict::kUnsure);
  EXPECT_FALSE(r.regression);
}

TEST(CompareSets, OneBadSeedIsUnsureNotARegression) {
  // A single run 0.3 m worse moves the mean by 3.75 cm, far beyond the 5 mm
  // tolerance; the sign test asks whether the runs agree, and one does not make it.
  std::vector<double> shift(8, 0.0);
  shift[3] = 0.3;
  const Sets s = WriteSets(shift, "one_bad");
  const SetCompareResult r = CompareResultSets(s.base, s.cand, CompareOptions());
  const auto& f = FindSet(r, "error_vicon_m.median");
  EXPECT_NEAR(f.delta_mean, 0.3 / 8, 1e-9);
  EXPECT_EQ(f.worse, 1);
  EXPECT_EQ(f.same, 7);
  EXPECT_EQ(f.verdict, Verdict::kUnsure);
  EXPECT_FALSE(r.regression);
  // Not at a loose level either: one pair of one split has p = 1.
  CompareOptions loose;
  loose.alpha = 0.5;
  EXPECT_FALSE(CompareResultSets(s.base, s.cand, loose).regression);
}

TEST(CompareSets, ShowPrintsAFigurePairByPair) {
  const Sets s = WriteSets({0.012, 0.0, -0.012}, "show");
  const SetCompareResult r = CompareResultSets(s.base, s.cand, CompareOptions());
  const auto& f = FindSet(r, "error_vicon_m.median");
  ASSERT_EQ(f.each.size(), 3u);
  EXPECT_EQ(f.each_pair, (std::vector<std::string>{"seed1", "seed2", "seed3"}));
  EXPECT_EQ(f.each[0].verdict, Verdict::kWorse);
  EXPECT_EQ(f.each[1].verdict, Verdict::kSame);
  EXPECT_EQ(f.each[2].verdict, Verdict::kBetter);
  const std::string text =
      FormatSetFigurePairs(r, {"error_vicon_m.med*"}, "base", "cand");
  EXPECT_NE(text.find("error_vicon_m.median by pair (tolerance 0.005; unsure"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("seed1"), std::string::npos);
  EXPECT_NE(text.find("+0.012000  worse"), std::string::npos) << text;
  EXPECT_NE(text.find("-0.012000  better"), std::string::npos) << text;
  EXPECT_THROW(FormatSetFigurePairs(r, {"no.such.*"}, "base", "cand"), OptionError);
}

TEST(CompareSets, RunsPairByNameInNaturalOrder) {
  const Sets s = WriteSets(std::vector<double>(11, 0.0), "natural");
  const SetCompareResult r = CompareResultSets(s.base, s.cand, CompareOptions());
  ASSERT_EQ(r.pairs.size(), 11u);
  EXPECT_EQ(r.pairs[0], "seed1");
  EXPECT_EQ(r.pairs[1], "seed2");
  EXPECT_EQ(r.pairs[9], "seed10");
  EXPECT_EQ(r.pairs[10], "seed11");
  EXPECT_FALSE(r.regression);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings[0];
}

TEST(CompareSets, WarningsAreGatheredOverThePairs) {
  const Sets s = WriteSets(std::vector<double>(3, 0.0), "warnings");
  FixtureSpec other;
  other.options = {{"cloud.voxel.leaf_size_m", "0.04"}, {"mvs.enabled", "true"}};
  WriteFixtureResults(s.cand / "seed2", other);
  fs::create_directories(s.cand / "unfinished");
  const SetCompareResult r = CompareResultSets(s.base, s.cand, CompareOptions());
  ASSERT_EQ(r.warnings.size(), 3u);
  // Three pairs cannot reach p < 0.05 in any split.
  EXPECT_NE(r.warnings[0].find("left out: unfinished"), std::string::npos)
      << r.warnings[0];
  EXPECT_NE(r.warnings[1].find("3 pair(s): below 6"), std::string::npos) << r.warnings[1];
  EXPECT_NE(r.warnings[2].find("in 1 of 3 pairs (seed2)"), std::string::npos)
      << r.warnings[2];
  EXPECT_NE(r.warnings[2].find("cloud.voxel.leaf_size_m: 0.03 vs 0.04"),
            std::string::npos)
      << r.warnings[2];
}

TEST(CompareSets, ASweepPointOnSeveralSequencesIsASet) {
  // sweep.h's layout: DIR/points/<id>-s<k>, no DIR/points/<id>.
  const fs::path points = ScratchDir("compare_sets_sweep") / "points";
  FixtureSpec worse;
  worse.base_error_m += 0.012;
  // The folder names as the sweep makes them.
  const std::vector<SweepPoint> grid = ExpandGrid({ParseGridSpec("a=1,2")});
  for (const SweepRun& run : SweepRuns(grid, 6))
    WriteFixtureResults(points / run.folder, run.point == 0 ? FixtureSpec() : worse);
  ASSERT_TRUE(fs::exists(points / "0000-s00")) << "sweep.h's layout changed";
  EXPECT_TRUE(IsResultsSet(points / "0000"));
  EXPECT_FALSE(IsResultsSet(points / "0002"));
  EXPECT_FALSE(IsResultsSet(points / "0000-s00"));  // one run
  const SetCompareResult r =
      CompareResultSets(points / "0000", points / "0001", CompareOptions());
  ASSERT_EQ(r.pairs.size(), 6u);
  EXPECT_EQ(r.pairs[0], "s00");
  EXPECT_EQ(FindSet(r, "error_vicon_m.median").verdict, Verdict::kWorse);
  EXPECT_THROW(CompareResultSets(points / "0000", points / "0002", CompareOptions()),
               InputError);
}

TEST(CompareSets, UnpairedOrMissingRunsAreErrors) {
  const Sets s = WriteSets(std::vector<double>(3, 0.0), "unpaired");
  fs::remove_all(s.cand / "seed2");
  try {
    CompareResultSets(s.base, s.cand, CompareOptions());
    FAIL() << "no error for an unpaired run";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.file(), s.base);
    EXPECT_NE(m.find("seed2"), std::string::npos) << m;
    EXPECT_NE(m.find("pair up by sub-folder name"), std::string::npos) << m;
  }
  // An incomplete run in a pair: ReadResultsFolder's error names its file.
  WriteFixtureResults(s.cand / "seed2", FixtureSpec());
  fs::remove(s.cand / "seed2" / "joints.csv");
  EXPECT_THROW(CompareResultSets(s.base, s.cand, CompareOptions()), InputError);
  // A folder with no run at all is not a set.
  const fs::path empty = ScratchDir("compare_sets_empty");
  EXPECT_FALSE(IsResultsSet(empty));
  EXPECT_TRUE(IsResultsSet(s.base));
  EXPECT_FALSE(IsResultsSet(s.base / "seed1"));  // a run, not a set
  EXPECT_THROW(CompareResultSets(empty, s.cand, CompareOptions()), InputError);
  CompareOptions bad;
  bad.alpha = 1.5;
  EXPECT_THROW(CompareResultSets(s.base, s.base, bad), OptionError);
}

}  // namespace
}  // namespace mkpose
