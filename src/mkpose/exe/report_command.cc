// mkpose report RESULTS [--no-plots] [--beside OTHER [--labels A,B]]
#include <cstdio>
#include <fstream>
#include <optional>

#include "mkpose/eval/compare.h"
#include "mkpose/eval/report.h"
#include "mkpose/exe/command.h"
#include "mkpose/util/error.h"
#include "mkpose/util/file.h"

namespace mkpose {

namespace {
const char kUsage[] =
    "usage: mkpose report RESULTS [--no-plots] [--beside OTHER [--labels A,B]]\n"
    "\n"
    "Prints the tables of a results folder again (headline figures beside the paper's,\n"
    "frame-set outcomes, per-joint errors, latency per stage, graph and labels when MVS\n"
    "ran), draws RESULTS/plots/*.png with scripts/plots.py (matplotlib) and rewrites\n"
    "RESULTS/report.md. A folder that mkpose run did not finish is refused.\n"
    "\n"
    "  --no-plots   do not run plots.py (report.md links the plots already there)\n"
    "  --beside OTHER  add a side-by-side table of RESULTS and another run of the same\n"
    "               sequence (e.g. the same run with --set mvs.enabled=false) to report.md\n"
    "  --labels A,B column names of that table (default: the two folder names)\n"
    "\n"
    "Environment: MKPOSE_PYTHON (default /usr/bin/python3, else python3 on PATH),\n"
    "MKPOSE_SCRIPTS_DIR (default: <binary>/../../scripts, "
    "<binary>/../share/mkpose/scripts,\n"
    "then the source tree mkpose was built from).\n"
    "Exit status: 0 done, 1 bad input or a plot failed, 2 usage.\n";
}  // namespace

int RunReport(int argc, char** argv) {
  Args args(argc, argv, kUsage);
  if (args.HelpRequested()) {
    std::printf("%s", kUsage);
    return 0;
  }
  const bool no_plots = args.Flag("--no-plots");
  std::string beside, labels;
  const bool has_beside = args.Value("--beside", &beside);
  const bool has_labels = args.Value("--labels", &labels);
  if (has_labels && !has_beside) throw UsageError("--labels goes with --beside");
  const std::vector<std::string> positional = args.Positional();
  if (positional.size() != 1) throw UsageError("expected exactly one RESULTS folder");
  const ResultsFolder results = ReadResultsFolder(positional[0], ResultsNeed::kFull);
  // Everything --beside and --labels need is read and checked before a table
  // is printed or report.md touched: a bad one leaves the folder as it was.
  std::string a = results.dir.filename().string(), b;
  std::optional<ResultsFolder> other;
  if (has_beside) {
    other = ReadResultsFolder(beside, ResultsNeed::kTables);
    b = other->dir.filename().string();
    if (has_labels) SplitLabels(labels, &a, &b);
  }
  for (const ReportTable& t : ReportTables(results))
    std::printf("%s\n", RenderText(t).c_str());
  std::fflush(stdout);

  PlotNotes notes =
      no_plots ? ExistingPlots(results.dir) : DrawPlots(results.dir, PlotOptions());
  for (const std::string& s : notes.skipped) std::printf("plot skipped: %s\n", s.c_str());
  const std::filesystem::path md = results.dir / "report.md";
  std::string text = ReportMarkdown(results, notes);
  if (other) {
    // The runs side by side (issue 6: MVS on and off on the same sequence).
    CompareOptions co;
    const CompareResult cmp = CompareResults(*other, results, co);
    text += "\n## Beside " + b + " (`" + other->dir.string() + "`)\n\n" +
            FormatCompareMarkdown(cmp, b, a, false) + "\n";
    for (const std::string& w : cmp.warnings) text += "- note: " + w + "\n";
  }
  // Whole or not at all: written beside it, then renamed over it.
  const std::filesystem::path tmp = md.string() + ".tmp";
  std::error_code ec;
  try {
    WriteText(tmp, text);
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::filesystem::rename(tmp, md, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(md, "cannot be written");
  }
  std::printf("wrote %s (%zu plots in %s)\n", md.string().c_str(), notes.written.size(),
              (results.dir / "plots").string().c_str());
  if (!notes.error.empty()) {
    std::fprintf(stderr, "mkpose report: error: %s\n", notes.error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace mkpose
