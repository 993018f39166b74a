#include "mkpose/eval/sweep.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "mkpose/eval/results_io.h"
#include "mkpose/util/error.h"
#include "mkpose/util/log.h"
#include "results_fixture.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace {

using testing::ScratchDir;

std::string ReadAll(const fs::path& f) {
  std::ifstream in(f);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SweepOptions FakeOptions(const fs::path& root) {
  SetQuiet(true);
  SweepOptions o;
  o.runner = {std::string(MKPOSE_SOURCE_DIR) + "/tests/eval/fake_run.sh", "run"};
  fs::create_directories(root / "sequence");
  o.sequences = {fs::absolute(root / "sequence").string()};
  o.out_dir = root / "sweep";
  o.jobs = 2;
  o.progress = false;
  return o;
}

// a in {0.03, 0.05, 0.07} x b in 0:0.1:0.05 -> the fake's error is lowest at
// a = 0.05, b = 0.05 (0.1 + 10 * sum((v - 0.05)^2)).
std::vector<GridAxis> Grid() {
  return {ParseGridSpec("a=0.03,0.05,0.07"), ParseGridSpec("b=0:0.1:0.05")};
}

TEST(Sweep, ParsesListsAndRanges) {
  GridAxis a = ParseGridSpec("cloud.voxel.leaf_size_m=0.02,0.03");
  EXPECT_EQ(a.key, "cloud.voxel.leaf_size_m");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.02", "0.03"}));
  EXPECT_EQ(ParseGridSpec("x=0.1:0.3:0.1").values,
            (std::vector<std::string>{"0.1", "0.2", "0.3"}));  // no 0.30000000000000004
  EXPECT_EQ(ParseGridSpec("n=1:10:4").values, (std::vector<std::string>{"1", "5", "9"}));
  EXPECT_EQ(ParseGridSpec("mode=fast").values, (std::vector<std::string>{"fast"}));
  EXPECT_EQ(ParseGridSpec("t=12:30").values,
            (std::vector<std::string>{"12:30"}));  // not a range
  for (const char* bad :
       {"x", "=1", "x=", "x=1,,2", "x=0:1:0", "x=1:0:0.5", "x=0:1:-1", "x=0.02,0.02"})
    EXPECT_THROW(ParseGridSpec(bad), UsageError) << bad;
}

TEST(Sweep, ExpandsTheCartesianProductInGridOrder) {
  std::vector<SweepPoint> p = ExpandGrid(Grid());
  ASSERT_EQ(p.size(), 9u);
  EXPECT_EQ(p[0].id, "0000");
  EXPECT_EQ(p[8].id, "0008");
  EXPECT_EQ(p[1].settings, (std::vector<std::pair<std::string, std::string>>{
                               {"a", "0.03"}, {"b", "0.05"}}));
  EXPECT_EQ(p[3].settings[0].second, "0.05");  // first axis slowest
  EXPECT_THROW(ExpandGrid({ParseGridSpec("a=1"), ParseGridSpec("a=2")}), UsageError);
}

TEST(Sweep, RunsEveryPointWritesTheTableAndNamesTheBest) {
  fs::path root = ScratchDir("sweep_run");
  SweepOptions o = FakeOptions(root);
  SweepResult r = RunSweepGrid(o, Grid());
  EXPECT_EQ(r.ran, 9);
  ASSERT_EQ(r.rows.size(), 9u);
  ASSERT_EQ(r.best, 4);  // a = 0.05, b = 0.05
  EXPECT_NE(r.best_text.find("0004 a=0.05 b=0.05 = 0.1"), std::string::npos)
      << r.best_text;
  CsvTable t = ReadCsv(o.out_dir / "sweep.csv");
  ASSERT_EQ(t.rows.size(), 9u);
  EXPECT_EQ(t.header[0], "point");
  EXPECT_EQ(t.header[1], "a");
  EXPECT_EQ(t.header[2], "b");
  EXPECT_EQ(t.header[3], "error_vicon_m.median");
  for (size_t i = 0; i < t.rows.size(); ++i) {
    double a = std::stod(t.rows[i][1]), b = std::stod(t.rows[i][2]);
    double expected = 0.1 + 10 * ((a - 0.05) * (a - 0.05) + (b - 0.05) * (b - 0.05));
    EXPECT_NEAR(t.Number(i, 3), expected, 2e-6) << i;
  }
  EXPECT_EQ(t.rows[0][t.RequireColumn("frame_sets_with_posture")], "10");
  EXPECT_EQ(t.rows[0][t.RequireColumn("error_truth_m.median")], "");  // null: empty cell
  EXPECT_NE(ReadAll(o.out_dir / "best.txt").find("--set a=0.05 --set b=0.05"),
            std::string::npos);
  // Each child got --threads 1 (config.yml of the fake records it).
  EXPECT_NE(ReadAll(o.out_dir / "points/0000/config.yml").find("threads: 1"),
            std::string::npos);
  // Best by another figure and direction.
  r = CollectSweep(o.out_dir, "error_vicon_m.median:max");
  EXPECT_EQ(r.best, 0);
  EXPECT_THROW(CollectSweep(o.out_dir, "graph.fewer_edges_pct"),
               UsageError);  // no direction
}

TEST(Sweep, ResumesSkippingFinishedPoints) {
  fs::path root = ScratchDir("sweep_resume");
  SweepOptions o = FakeOptions(root);
  RunSweepGrid(o, Grid());
  std::string first = ReadAll(o.out_dir / "sweep.csv");
  SweepResult again = RunSweepGrid(o, Grid());
  EXPECT_EQ(again.ran, 0);
  EXPECT_EQ(again.skipped, 9);
  // A point killed mid-run leaves only its .partial folder: it runs again.
  fs::rename(o.out_dir / "points/0002", o.out_dir / "points/0002.partial");
  fs::remove(o.out_dir / "points/0005/summary.json");
  SweepResult third = RunSweepGrid(o, Grid());
  EXPECT_EQ(third.ran, 2);
  EXPECT_FALSE(fs::exists(o.out_dir / "points/0002.partial"));
  EXPECT_EQ(ReadAll(o.out_dir / "sweep.csv"), first);
  // Another grid in the same folder is refused.
  EXPECT_THROW(RunSweepGrid(o, {ParseGridSpec("a=0.01,0.02")}), InputError);
}

TEST(Sweep, AChildsErrorStopsTheSweepAndIsShown) {
  fs::path root = ScratchDir("sweep_fail");
  SweepOptions o = FakeOptions(root);
  try {
    RunSweepGrid(o, {ParseGridSpec("bogus.key=1,2,3")});
    FAIL();
  } catch (const OptionError& e) {
    std::string m = e.what();
    // Either point may fail first (2 jobs): both are bad.
    EXPECT_NE(m.find("(bogus.key="), std::string::npos) << m;
    EXPECT_NE(m.find("failed with exit status 1"), std::string::npos) << m;
    EXPECT_NE(m.find("unknown option 'bogus.key'"), std::string::npos) << m;
    EXPECT_NE(m.find("a (double): first"), std::string::npos) << m;  // the valid ones
  }
  EXPECT_FALSE(fs::exists(o.out_dir / "sweep.csv"));
  fs::path root2 = ScratchDir("sweep_fail_check");
  SweepOptions o2 = FakeOptions(root2);
  try {
    RunSweepGrid(o2, {ParseGridSpec("a=0.1,-1")});
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("a = -1 must be >= 0"), std::string::npos)
        << e.what();
  }
  SweepOptions bad = o;
  bad.runner = {"/nonexistent/mkpose", "run"};
  bad.out_dir = root / "other";
  EXPECT_THROW(RunSweepGrid(bad, Grid()), OptionError);
  bad = o;
  bad.jobs = 0;
  EXPECT_THROW(RunSweepGrid(bad, Grid()), OptionError);
}

TEST(Sweep, EmittedJobsRunByGnuParallelCollectToTheSameTable) {
  if (std::system("parallel --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "GNU parallel is not installed";
  fs::path root = ScratchDir("sweep_parallel");
  SweepOptions o = FakeOptions(root);
  RunSweepGrid(o, Grid());
  const std::string reference = ReadAll(o.out_dir / "sweep.csv");

  SweepOptions e = o;
  e.out_dir = root / "emitted";
  fs::path jobs = root / "jobs.txt";
  EXPECT_EQ(EmitSweepJobs(e, Grid(), jobs), 9);
  std::string lines = ReadAll(jobs);
  EXPECT_NE(lines.find(fs::absolute(e.out_dir / "points/0000").string()),
            std::string::npos);
  EXPECT_NE(lines.find("--set a=0.03 --set b=0 --threads 1"), std::string::npos) << lines;
  // Not run yet: collecting names the missing points.
  try {
    CollectSweep(e.out_dir, "error_vicon_m.median");
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(
        std::string(err.what()).find("9 of 9 points have no complete results folder"),
        std::string::npos)
        << err.what();
  }
  std::string cmd = "parallel --will-cite -j2 < '" + jobs.string() + "' > '" +
                    (root / "parallel.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(root / "parallel.log");
  SweepResult r = CollectSweep(e.out_dir, "error_vicon_m.median");
  EXPECT_EQ(r.best, 4);
  EXPECT_EQ(ReadAll(e.out_dir / "sweep.csv"), reference);
  // Re-emitting after the runs: nothing left to do.
  EXPECT_EQ(EmitSweepJobs(e, Grid(), jobs), 0);
}

// Three sequences whose fake scores are offset by 0, 0.3 and 0.03 (a seed
// that is much harder than the others): every point runs on each, sweep.csv
// gives the mean, sweep_runs.csv each run, and the best point is the best mean.
TEST(Sweep, SeveralSequencesAreAveragedPerPoint) {
  fs::path root = ScratchDir("sweep_multi");
  SweepOptions o = FakeOptions(root);
  const std::vector<double> offsets = {0, 0.3, 0.03};
  o.sequences.clear();
  for (size_t k = 0; k < offsets.size(); ++k) {
    const fs::path seq = root / ("seq" + std::to_string(k));
    fs::create_directories(seq);
    std::ofstream(seq / "offset") << offsets[k];
    o.sequences.push_back(fs::absolute(seq).string());
  }
  const std::vector<GridAxis> grid = {ParseGridSpec("a=0.03,0.05,0.08")};
  SweepResult r = RunSweepGrid(o, grid);
  EXPECT_EQ(r.ran, 3);
  ASSERT_EQ(r.rows.size(), 3u);
  ASSERT_EQ(r.best, 1);  // a = 0.05
  for (const char* folder : {"0000-s00", "0000-s02", "0002-s01"})
    EXPECT_TRUE(IsCompleteResults(o.out_dir / "points" / folder)) << folder;
  EXPECT_FALSE(fs::exists(o.out_dir / "points/0000"));
  // Each run got its own sequence.
  EXPECT_NE(ReadAll(o.out_dir / "points/0001-s01/config.yml").find(o.sequences[1]),
            std::string::npos);
  CsvTable t = ReadCsv(o.out_dir / "sweep.csv");
  ASSERT_EQ(t.rows.size(), 3u);
  const size_t median = t.RequireColumn("error_vicon_m.median");
  const double mean_offset = (0 + 0.3 + 0.03) / 3;
  for (size_t i = 0; i < 3; ++i) {
    const double a = std::stod(t.rows[i][1]);
    EXPECT_NEAR(t.Number(i, median), 0.1 + mean_offset + 10 * (a - 0.05) * (a - 0.05),
                2e-6)
        << i;
  }
  CsvTable runs = ReadCsv(o.out_dir / "sweep_runs.csv");
  ASSERT_EQ(runs.rows.size(), 9u);
  EXPECT_EQ(runs.header[0], "point");
  EXPECT_EQ(runs.header[1], "sequence");
  EXPECT_EQ(runs.header[2], "a");
  EXPECT_EQ(runs.rows[4][0], "0001");
  EXPECT_EQ(runs.rows[4][1], o.sequences[1]);
  EXPECT_NEAR(runs.Number(4, runs.RequireColumn("error_vicon_m.median")), 0.4, 2e-6);
  // best.txt gives the spread of the best point over the sequences.
  EXPECT_NE(r.best_text.find("0001 a=0.05 = 0.210000 (mean of 3 sequences; 0.1 to 0.4)"),
            std::string::npos)
      << r.best_text;
  // ... and how it fares against the first point, sequence by sequence:
  // a = 0.05 beats a = 0.03 by 10 * 0.02^2 on each of the three.
  EXPECT_NE(
      r.best_text.find("against 0000 a=0.03: better on 3, worse on 0, equal on 0 of 3 "
                       "sequences (sign test p = 0.25)"),
      std::string::npos)
      << r.best_text;
  // Resumed: nothing to run; one run lost runs again and the table is the same.
  const std::string table = ReadAll(o.out_dir / "sweep.csv");
  fs::remove(o.out_dir / "points/0002-s01/summary.json");
  SweepResult again = RunSweepGrid(o, grid);
  EXPECT_EQ(again.ran, 1);
  EXPECT_EQ(again.skipped, 2);
  EXPECT_EQ(ReadAll(o.out_dir / "sweep.csv"), table);
  // Collect reads the sequences from sweep.json; a missing run is named.
  SweepResult collected = CollectSweep(o.out_dir, "error_vicon_m.median");
  EXPECT_EQ(collected.best, 1);
  EXPECT_EQ(ReadAll(o.out_dir / "sweep.csv"), table);
  fs::remove_all(o.out_dir / "points/0001-s02");
  try {
    CollectSweep(o.out_dir, "error_vicon_m.median");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1 of 9 runs (points x sequences) have no "
                                         "complete results folder: 0001-s02"),
              std::string::npos)
        << e.what();
  }
  // The same sweep folder with other sequences is another sweep.
  SweepOptions fewer = o;
  fewer.sequences.pop_back();
  EXPECT_THROW(RunSweepGrid(fewer, grid), InputError);
  // A sequence given twice is an option error; job lines name every run.
  SweepOptions twice = o;
  twice.sequences.push_back(o.sequences[0]);
  twice.out_dir = root / "twice";
  EXPECT_THROW(RunSweepGrid(twice, grid), OptionError);
  SweepOptions e = o;
  e.out_dir = root / "emitted";
  const fs::path jobs = root / "jobs.txt";
  EXPECT_EQ(EmitSweepJobs(e, grid, jobs), 9);
  const std::string lines = ReadAll(jobs);
  EXPECT_NE(lines.find(o.sequences[2] + " --out " +
                       fs::absolute(e.out_dir / "points/0002-s02").string()),
            std::string::npos)
      << lines;
}

TEST(Sweep, ShellQuote) {
  EXPECT_EQ(ShellQuote("/abs/path"), "/abs/path");
  EXPECT_EQ(ShellQuote("a=0.5"), "a=0.5");
  EXPECT_EQ(ShellQuote("with space"), "'with space'");
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(ShellQuote(""), "''");
  EXPECT_EQ(ShellQuote("$HOME"), "'$HOME'");
}

}  // namespace
}  // namespace mkpose
