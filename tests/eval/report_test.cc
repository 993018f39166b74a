#include "mkpose/eval/report.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "mkpose/util/error.h"
#include "results_fixture.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace {

using testing::FixtureSpec;
using testing::ScratchDir;
using testing::WriteFixtureResults;

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  for (const std::string& x : v)
    if (x.rfind(s, 0) == 0) return true;
  return false;
}

PlotOptions SourcePlots() {
  PlotOptions o;
  o.scripts_dir = std::string(MKPOSE_SOURCE_DIR) + "/scripts";
  return o;
}

bool HaveMatplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

TEST(Report, TablesHoldOurFiguresBesideThePapers) {
  fs::path dir = ScratchDir("report_tables") / "run";
  WriteFixtureResults(dir, FixtureSpec());
  ResultsFolder r = ReadResultsFolder(dir);
  std::vector<ReportTable> tables = ReportTables(r);
  ASSERT_EQ(tables.size(), 6u);  // headline, outcomes, joints, latency, graph, labels
  std::string text = RenderText(tables[0]);
  EXPECT_NE(text.find("0.140 ± 0.082"), std::string::npos) << text;
  EXPECT_NE(text.find("0.149 ± 0.082 (T-pose, Fig. 3)"), std::string::npos);
  EXPECT_NE(text.find("570.40 ± 121.68"), std::string::npos);
  // The fixture's cumulative medians: blobs at 276.80 ms, label at 588.70 ms.
  EXPECT_NE(text.find("276.80"), std::string::npos);
  EXPECT_NE(text.find("588.70  ~588.70"), std::string::npos) << text;
  EXPECT_NE(text.find("24.0"), std::string::npos);
  // Joints: 20 + All.
  EXPECT_EQ(tables[2].rows.size(), 21u);
  EXPECT_EQ(tables[2].rows[7][1], "LHand");
  EXPECT_EQ(tables[2].rows[7][2], "0.147");
  // Labels: 488 of 800 unambiguous per frame set = 61 %.
  std::string labels = RenderText(tables[5]);
  EXPECT_NE(labels.find("61.0"), std::string::npos) << labels;
  std::string md = ReportMarkdown(r, PlotNotes());
  EXPECT_NE(
      md.find("| median joint error vs Vicon, ± std (m) | 0.140 ± 0.082 | 0.149 ± 0.082"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("no plots"), std::string::npos);
}

TEST(Report, ContactTableListsTheBiggestContactsAndSumsTheRest) {
  const Json g = ParseJson(
      R"({"invalid_by_contact": {"Pelvis-LHand": {"naive": 100, "refined": 20, "kept_pct": 20},
          "LHand-LThigh": {"naive": 40, "refined": 10, "kept_pct": 25},
          "Torso-LHand": {"naive": 10, "refined": 0, "kept_pct": 0},
          "LThigh-RThigh": {"naive": 10, "refined": 5, "kept_pct": 50}}})",
      "graph");
  const ReportTable t = ContactTable(g, 2);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0], (std::vector<std::string>{"Pelvis-LHand", "100", "20", "20.0"}));
  EXPECT_EQ(t.rows[1][0], "LHand-LThigh");
  EXPECT_EQ(t.rows[2], (std::vector<std::string>{"the other 2", "20", "5", "25.0"}));
  EXPECT_TRUE(
      ContactTable(ParseJson(R"({"invalid_by_contact": null})", "g")).rows.empty());
  EXPECT_TRUE(ContactTable(Json()).rows.empty());
  // Rendered without a title: no "###" line (report.md gives its own heading).
  ReportTable untitled = t;
  untitled.title.clear();
  EXPECT_EQ(RenderMarkdown(untitled).rfind("| contact |", 0), 0u);
}

TEST(Report, MvsOffLeavesGraphTablesOut) {
  fs::path dir = ScratchDir("report_mvs_off") / "run";
  FixtureSpec spec;
  spec.mvs = false;
  spec.truth = false;
  WriteFixtureResults(dir, spec);
  ResultsFolder r = ReadResultsFolder(dir);
  std::vector<ReportTable> tables = ReportTables(r);
  EXPECT_EQ(tables.size(), 4u);
  EXPECT_NE(RenderText(tables[0]).find("MVS off or not available"), std::string::npos);
}

TEST(Report, DrawsEveryPlotFromACompleteFolder) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib is not installed";
  fs::path dir = ScratchDir("report_plots") / "run";
  FixtureSpec spec;
  spec.views = true;
  spec.subjects = {"Worker1", "Worker2"};
  WriteFixtureResults(dir, spec);
  PlotNotes n = DrawPlots(dir, SourcePlots());
  EXPECT_EQ(n.error, "");
  for (const char* f : {"joint_errors.png", "error_over_time.png", "latency.png",
                        "graph.png", "overlay_k0.png"}) {
    EXPECT_TRUE(Contains(n.written, f)) << f;
    ASSERT_TRUE(fs::exists(dir / "plots" / f)) << f;
    EXPECT_GT(fs::file_size(dir / "plots" / f), 5000u) << f;
  }
  EXPECT_TRUE(n.skipped.empty());
  std::string md = ReportMarkdown(ReadResultsFolder(dir), n);
  EXPECT_NE(md.find("](plots/graph.png)"), std::string::npos);
}

TEST(Report, MissingOptionalInputsSkipPlotsWithANote) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib is not installed";
  fs::path dir = ScratchDir("report_skips") / "run";
  FixtureSpec spec;  // no views/
  WriteFixtureResults(dir, spec);
  fs::remove(dir / "latency.csv");
  PlotNotes n = DrawPlots(dir, SourcePlots());
  EXPECT_EQ(n.error, "");
  EXPECT_TRUE(Contains(n.written, "joint_errors.png"));
  EXPECT_TRUE(Contains(n.skipped, "graph.png: no views/"));
  EXPECT_TRUE(Contains(n.skipped, "latency.png: no latency.csv"));
  EXPECT_TRUE(Contains(n.skipped, "overlay_k<k>.png: no views/"));
  std::string md = ReportMarkdown(ReadResultsFolder(dir), n);
  EXPECT_NE(md.find("- skipped graph.png: no views/"), std::string::npos) << md;
  // Bad data in a plot's input: the plot fails with its reason, the others are drawn.
  std::ofstream(dir / "joints.csv")
      << "subject,joint,median_m,mean_m,std_m,p90_m,frames,"
         "truth_median_m,truth_mean_m,truth_std_m,truth_p90_m,"
         "truth_frames\nWorker1,Head,x,,,,,,,,,\n";
  n = DrawPlots(dir, SourcePlots());
  EXPECT_NE(n.error.find("failed joint_errors.png"), std::string::npos) << n.error;
  EXPECT_TRUE(Contains(n.written, "error_over_time.png"));
}

TEST(Report, MissingPythonOrScriptIsAClearError) {
  fs::path dir = ScratchDir("report_nopython") / "run";
  WriteFixtureResults(dir, FixtureSpec());
  PlotOptions o = SourcePlots();
  o.python = "/nonexistent/python3";
  try {
    DrawPlots(dir, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("python3-matplotlib"), std::string::npos)
        << e.what();
  }
  o = SourcePlots();
  o.scripts_dir = "/nonexistent";
  EXPECT_THROW(DrawPlots(dir, o), InputError);
}

TEST(Report, FindsTheScriptsDir) {
  setenv("MKPOSE_SCRIPTS_DIR", (std::string(MKPOSE_SOURCE_DIR) + "/scripts").c_str(), 1);
  EXPECT_TRUE(fs::exists(FindScriptsDir() / "plots.py"));
  setenv("MKPOSE_SCRIPTS_DIR", "/nonexistent", 1);
  EXPECT_THROW(FindScriptsDir(), InputError);
  unsetenv("MKPOSE_SCRIPTS_DIR");
  EXPECT_TRUE(fs::exists(FindScriptsDir() / "plots.py"));  // the source tree fallback
}

}  // namespace
}  // namespace mkpose
