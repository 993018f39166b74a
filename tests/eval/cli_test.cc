// The report, compare and sweep commands through the mkpose binary: exit codes
// and messages. Runs when the binary is built (MKPOSE_BINARY) or named by
// $MKPOSE_TEST_BINARY; skipped otherwise.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "mkpose/eval/results_io.h"
#include "mkpose/eval/sweep.h"
#include "results_fixture.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace {

using testing::FixtureSpec;
using testing::ScratchDir;
using testing::WriteFixtureResults;

std::string Binary() {
#ifdef MKPOSE_BINARY
  return MKPOSE_BINARY;
#else
  const char* env = std::getenv("MKPOSE_TEST_BINARY");
  return env != nullptr ? env : "";
#endif
}

struct Output {
  int status = -1;
  std::string text;  // stdout and stderr
};

Output Mkpose(const std::string& args) {
  Output o;
  std::string cmd = ShellQuote(Binary()) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) o.text.append(buf.data(), n);
  int s = pclose(p);
  o.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return o;
}

std::string Q(const fs::path& p) { return ShellQuote(p.string()); }

std::string ReadAll(const fs::path& f) {
  std::ifstream in(f);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Binary().empty() || !fs::exists(Binary())) GTEST_SKIP() << "no mkpose binary";
    Output help = Mkpose("compare --help");
    if (help.status != 0) GTEST_SKIP() << "this mkpose has no compare command";
  }
};

TEST_F(Cli, CompareExitCodes) {
  fs::path root = ScratchDir("cli_compare");
  WriteFixtureResults(root / "base", FixtureSpec());
  WriteFixtureResults(root / "same", FixtureSpec());
  FixtureSpec worse;
  worse.base_error_m = 0.160;
  WriteFixtureResults(root / "worse", worse);
  Output o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "same"));
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("no regression"), std::string::npos) << o.text;
  o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "worse"));
  EXPECT_EQ(o.status, 1) << o.text;
  EXPECT_NE(o.text.find("REGRESSION"), std::string::npos) << o.text;
  o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "worse") +
             " --tolerance errors=0.05");
  EXPECT_EQ(o.status, 0) << o.text;
  o = Mkpose("compare --side-by-side --labels 'MVS on,MVS off' " + Q(root / "base") +
             " " + Q(root / "same"));
  EXPECT_EQ(o.status, 0);
  EXPECT_NE(o.text.find("| figure | MVS on | MVS off | delta | verdict |"),
            std::string::npos);
  // Usage and bad input.
  EXPECT_EQ(Mkpose("compare --labels a,b,c " + Q(root / "base") + " " + Q(root / "same"))
                .status,
            2);  // three names are not two
  EXPECT_EQ(Mkpose("compare " + Q(root / "base")).status, 2);
  EXPECT_EQ(Mkpose("compare --bogus " + Q(root / "base") + " " + Q(root / "same")).status,
            2);
  o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "same") +
             " --tolerance nope=1");
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("no such figure"), std::string::npos) << o.text;
  fs::remove(root / "same" / "summary.json");
  o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "same"));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("summary.json: missing: not a complete results folder"),
            std::string::npos)
      << o.text;
}

TEST_F(Cli, CompareSetsOfRuns) {
  fs::path root = ScratchDir("cli_compare_sets");
  FixtureSpec worse;
  worse.base_error_m = 0.160;
  for (int k = 1; k <= 6; ++k) {
    const std::string run = "seed" + std::to_string(k);
    WriteFixtureResults(root / "base" / run, FixtureSpec());
    WriteFixtureResults(root / "same" / run, FixtureSpec());
    WriteFixtureResults(root / "worse" / run, worse);
  }
  Output o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "same"));
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("6 pairs: seed1, seed2"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("no regression"), std::string::npos) << o.text;
  o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "worse"));
  EXPECT_EQ(o.status, 1) << o.text;
  EXPECT_NE(o.text.find("REGRESSION"), std::string::npos) << o.text;
  // Six of six worse is p = 1/32: a regression at 0.05, not at 0.01.
  o = Mkpose("compare --alpha 0.01 " + Q(root / "base") + " " + Q(root / "worse"));
  EXPECT_EQ(o.status, 0) << o.text;
  o = Mkpose("compare --side-by-side " + Q(root / "base") + " " + Q(root / "worse"));
  EXPECT_EQ(o.status, 1) << o.text;
  EXPECT_NE(
      o.text.find("| figure | base (mean of 6) | worse (mean) | delta | pairs +/=/- |"),
      std::string::npos)
      << o.text;
  // A set against a single run, a bad level, an unpaired run: exit 1, named.
  o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "same" / "seed1"));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("is a set of runs"), std::string::npos) << o.text;
  o = Mkpose("compare --alpha 1 " + Q(root / "base") + " " + Q(root / "same"));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("--alpha = 1 must be a number in (0, 1)"), std::string::npos)
      << o.text;
  o = Mkpose("compare --show 'Worker1.Head.median_m' " + Q(root / "base") + " " +
             Q(root / "worse"));
  EXPECT_NE(o.text.find("Worker1.Head.median_m by pair"), std::string::npos) << o.text;
  o = Mkpose("compare --show nothing.like.it " + Q(root / "base") + " " +
             Q(root / "worse"));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("--show nothing.like.it: no figure"), std::string::npos)
      << o.text;
  EXPECT_EQ(o.text.find("6 pairs"), std::string::npos) << "printed before the error";
  EXPECT_EQ(Mkpose("compare --show x --side-by-side " + Q(root / "base") + " " +
                   Q(root / "worse"))
                .status,
            2);
  EXPECT_EQ(Mkpose("compare --show x " + Q(root / "base" / "seed1") + " " +
                   Q(root / "same" / "seed1"))
                .status,
            2);
  fs::remove_all(root / "same" / "seed4");
  o = Mkpose("compare " + Q(root / "base") + " " + Q(root / "same"));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("seed4"), std::string::npos) << o.text;
}

TEST_F(Cli, ReportWritesReportMdAndRefusesIncompleteFolders) {
  fs::path root = ScratchDir("cli_report");
  WriteFixtureResults(root / "run", FixtureSpec());
  Output o = Mkpose("report --no-plots " + Q(root / "run"));
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("0.149 ± 0.082"), std::string::npos);
  EXPECT_NE(ReadAll(root / "run" / "report.md").find("# mkpose report: tpose"),
            std::string::npos);
  fs::rename(root / "run", root / "run.partial");
  o = Mkpose("report " + Q(root / "run"));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("only the incomplete"), std::string::npos) << o.text;
  EXPECT_EQ(Mkpose("report").status, 2);
}

// A bad --beside or --labels is found before report.md is touched, and
// report.md is replaced whole (no report.md.tmp left).
TEST_F(Cli, ReportChecksItsOptionsBeforeWriting) {
  fs::path root = ScratchDir("cli_report_options");
  WriteFixtureResults(root / "run", FixtureSpec());
  WriteFixtureResults(root / "other", FixtureSpec());
  const std::string before = ReadAll(root / "run" / "report.md");
  Output o =
      Mkpose("report --no-plots " + Q(root / "run") + " --beside " + Q(root / "none"));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("no such results folder"), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find("0.149"), std::string::npos) << "tables printed before the check";
  o = Mkpose("report --no-plots " + Q(root / "run") + " --beside " + Q(root / "other") +
             " --labels onlyone");
  EXPECT_EQ(o.status, 2);
  EXPECT_EQ(ReadAll(root / "run" / "report.md"), before);
  o = Mkpose("report --no-plots " + Q(root / "run") + " --beside " + Q(root / "other") +
             " --labels A,B,C");
  EXPECT_EQ(o.status, 2);  // three names are not two
  o = Mkpose("report --no-plots " + Q(root / "run") + " --beside " + Q(root / "other") +
             " --labels A,B");
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(ReadAll(root / "run" / "report.md").find("## Beside B"), std::string::npos);
  EXPECT_FALSE(fs::exists(root / "run" / "report.md.tmp"));
}

TEST_F(Cli, SweepRunsEmitsAndCollects) {
  fs::path root = ScratchDir("cli_sweep");
  fs::create_directories(root / "seq");
  const std::string runner = "--runner " + ShellQuote(std::string(MKPOSE_SOURCE_DIR) +
                                                      "/tests/eval/fake_run.sh run");
  const std::string grid = " --grid a=0.03,0.05 --grid b=0:0.1:0.05 ";
  // The grid on these sequence folders with the fake runner, into `out`.
  auto sweep = [&](const std::string& sequences, const fs::path& out) {
    return Mkpose("sweep " + sequences + grid + "--jobs 2 --quiet --out " + Q(out) + " " +
                  runner);
  };
  Output o = sweep(Q(root / "seq"), root / "s");
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("best point by error_vicon_m.median (lower is better): 0004"),
            std::string::npos)
      << o.text;
  const std::string table = ReadAll(root / "s" / "sweep.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 7);  // header + 2 x 3 points
  if (std::system("parallel --version >/dev/null 2>&1") == 0) {
    o = Mkpose("sweep " + Q(root / "seq") + grid + "--emit-jobs " + Q(root / "jobs.txt") +
               " --out " + Q(root / "e") + " " + runner);
    ASSERT_EQ(o.status, 0) << o.text;
    ASSERT_EQ(std::system(("parallel --will-cite -j2 < " + Q(root / "jobs.txt") +
                           " >/dev/null 2>&1")
                              .c_str()),
              0);
    o = Mkpose("sweep --collect " + Q(root / "e"));
    ASSERT_EQ(o.status, 0) << o.text;
    EXPECT_EQ(ReadAll(root / "e" / "sweep.csv"), ReadAll(root / "s" / "sweep.csv"));
  }
  // A child's error (unknown option) is shown and the sweep stops with exit 1.
  o = Mkpose("sweep " + Q(root / "seq") + " --grid nope.key=1,2 --quiet --out " +
             Q(root / "bad") + " " + runner);
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("unknown option 'nope.key'"), std::string::npos) << o.text;
  EXPECT_EQ(Mkpose("sweep " + Q(root / "seq") + " --out " + Q(root / "x")).status, 2);
  EXPECT_EQ(Mkpose("sweep " + Q(root / "seq") + " --grid a=1 --out " + Q(root / "y") +
                   " --jobs 0")
                .status,
            1);
  EXPECT_EQ(Mkpose("sweep " + Q(root / "seq") + " --grid a=1:0:1 --out " + Q(root / "z"))
                .status,
            2);
  // Several sequences: each point on each, the mean in sweep.csv; a missing
  // sequence is named (exit 1), one given twice is a usage error (exit 2).
  fs::create_directories(root / "seq2");
  std::ofstream(root / "seq2" / "offset") << 0.2;
  o = sweep(Q(root / "seq") + " " + Q(root / "seq2"), root / "m");
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(
      o.text.find("0004 a=0.05 b=0.05 = 0.200000 (mean of 2 sequences; 0.1 to 0.3)"),
      std::string::npos)
      << o.text;
  const std::string runs = ReadAll(root / "m" / "sweep_runs.csv");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 13);  // header + 6 x 2 runs
  o = sweep(Q(root / "seq") + " " + Q(root / "nowhere"), root / "m2");
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("nowhere"), std::string::npos) << o.text;
  EXPECT_FALSE(fs::exists(root / "m2"));
  EXPECT_EQ(sweep(Q(root / "seq") + " " + Q(root / "seq"), root / "m3").status, 2);
}

}  // namespace
}  // namespace mkpose

namespace mkpose {
namespace {

// The real `mkpose run` under sweep, compare and report, on a tiny synthetic
// sequence. eval.view_frame_set only decides whether views/ is written, so
// both points must give the same deterministic figures.
TEST_F(Cli, RealRunUnderSweepCompareAndReport) {
  if (Mkpose("run --help").status != 0 || Mkpose("synth --help").status != 0)
    GTEST_SKIP() << "this mkpose has no run or synth command";
  fs::path root = ScratchDir("cli_real");
  // 1.3 s at 10 Hz: the T-pose hold (1 s) gives the initialisation its frames.
  Output o = Mkpose(
      "synth --scenario tpose --seconds 1.3 --seed 1 --set "
      "synth.kinect.frame_rate_hz=10 "
      "--out " +
      Q(root / "seq"));
  ASSERT_EQ(o.status, 0) << o.text;
  o = Mkpose("sweep " + Q(root / "seq") +
             " --grid eval.view_frame_set=-1,-2 --jobs 2 --quiet --out " + Q(root / "s"));
  ASSERT_EQ(o.status, 0) << o.text;
  CsvTable t = ReadCsv(root / "s" / "sweep.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  for (const char* f :
       {"error_vicon_m.median", "error_vicon_m.p90", "frame_sets_with_posture",
        "graph.fewer_edges_pct", "labels.unambiguous_pct"}) {
    int c = t.RequireColumn(f);
    EXPECT_EQ(t.rows[0][c], t.rows[1][c]) << f;
  }
  EXPECT_FALSE(fs::exists(root / "s/points/0000/views"));
  EXPECT_TRUE(fs::exists(root / "s/points/0001/views"));
  // The two points differ only in the varied option: compare warns unless told.
  o = Mkpose("compare " + Q(root / "s/points/0000") + " " + Q(root / "s/points/0001"));
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("eval.view_frame_set: -1 vs -2"), std::string::npos) << o.text;
  o = Mkpose("compare --expect-diff eval.view_frame_set " + Q(root / "s/points/0000") +
             " " + Q(root / "s/points/0001"));
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_EQ(o.text.find("warning"), std::string::npos) << o.text;
  // Report with plots (views/ present in point 0001).
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0) {
    o = Mkpose("report " + Q(root / "s/points/0001"));
    EXPECT_EQ(o.status, 0) << o.text;
    for (const char* f : {"joint_errors.png", "error_over_time.png", "latency.png"})
      EXPECT_TRUE(fs::exists(root / "s/points/0001/plots" / f)) << f << "\n" << o.text;
  }
  // Bad keys and values are surfaced from the child, and the sweep stops.
  o = Mkpose("sweep " + Q(root / "seq") + " --grid eval.no_such_option=1 --quiet --out " +
             Q(root / "bad1"));
  EXPECT_EQ(o.status, 1) << o.text;
  EXPECT_NE(o.text.find("eval.no_such_option"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("eval.view_frame_set"), std::string::npos)
      << o.text;  // valid ones
  o = Mkpose("sweep " + Q(root / "seq") +
             " --grid eval.view_frame_set=-5 --quiet --out " + Q(root / "bad2"));
  EXPECT_EQ(o.status, 1) << o.text;
  EXPECT_NE(o.text.find("view_frame_set = -5 must be >= -2"), std::string::npos)
      << o.text;
}

}  // namespace
}  // namespace mkpose
