// mkpose compare BASELINE CANDIDATE [--tolerance key=value ...]
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "mkpose/eval/compare.h"
#include "mkpose/exe/command.h"
#include "mkpose/util/error.h"

namespace mkpose {

namespace {
const char kUsage[] =
    "usage: mkpose compare BASELINE CANDIDATE [--tolerance key=value ...]\n"
    "                      [--expect-diff OPTION ...] [--side-by-side [--all-joints]]\n"
    "                      [--labels NAME1,NAME2] [--alpha P] [--show FIGURE ...]\n"
    "\n"
    "Compares two results folders (or a results/reference/<scenario> folder): every\n"
    "headline figure of summary.json and every per-joint figure of joints.csv, with its\n"
    "delta and a verdict (better, same, worse, changed, missing, info) against its\n"
    "tolerance. Warns when the runs differ in sequence or in options (config.yml).\n"
    "\n"
    "BASELINE and CANDIDATE may also be sets of runs: folders of results folders (one\n"
    "per seed, say), paired by sub-folder name. Each pair is compared as above; a\n"
    "figure is then better or worse when the pairs better and worse beyond tolerance\n"
    "split unevenly enough (two-sided exact sign test, p < alpha), unsure when some\n"
    "pairs moved but not that unevenly; the table gives the means over the pairs.\n"
    "A sweep point run on several sequences is such a set too: SWEEP/points/<id>\n"
    "(its runs SWEEP/points/<id>-s<k> pair up by sequence).\n"
    "\n"
    "  --tolerance key=value  key: a figure (error_vicon_m.median, "
    "Worker1.Head.median_m),\n"
    "                         a glob ('*.p90_m', 'graph.*') or a class (errors, counts,\n"
    "                         percentages, timings); value: absolute (0.01), relative\n"
    "                         (10%) or info (never a regression). Defaults: errors\n"
    "                         0.005 m, counts and percentages 10%, timings info.\n"
    "  --expect-diff OPTION   an option (glob) that is meant to differ: no warning\n"
    "  --side-by-side         a markdown table for report.md (headline figures and each\n"
    "                         subject's All row; --all-joints: every joint)\n"
    "  --labels A,B           column names (default: the folder names)\n"
    "  --alpha P              sets of runs: the sign test's level (default 0.05; with\n"
    "                         fewer than 6 pairs no figure can reach it)\n"
    "  --show FIGURE          sets of runs: also print FIGURE (a name or a glob) pair\n"
    "                         by pair, to see which runs moved\n"
    "\n"
    "Exit status: 0 no regression, 1 a figure is worse beyond its tolerance (or bad\n"
    "input: an incomplete results folder, a bad tolerance), 2 usage.\n";
}  // namespace

int RunCompare(int argc, char** argv) {
  Args args(argc, argv, kUsage);
  if (args.HelpRequested()) {
    std::printf("%s", kUsage);
    return 0;
  }
  CompareOptions options;
  options.tolerances = args.Values("--tolerance");
  options.expected_option_differences = args.Values("--expect-diff");
  const bool markdown = args.Flag("--side-by-side");
  const bool all_joints = args.Flag("--all-joints");
  std::string alpha;
  if (args.Value("--alpha", &alpha)) {
    char* end = nullptr;
    options.alpha = std::strtod(alpha.c_str(), &end);
    if (alpha.empty() || *end != '\0' || !(options.alpha > 0 && options.alpha < 1))
      throw OptionError("--alpha = " + alpha + " must be a number in (0, 1)");
  }
  const std::vector<std::string> show = args.Values("--show");
  if (!show.empty() && markdown)
    throw UsageError("--show prints text tables: it does not go with --side-by-side");
  std::string labels;
  const bool have_labels = args.Value("--labels", &labels);
  const std::vector<std::string> positional = args.Positional();
  if (positional.size() != 2) throw UsageError("expected BASELINE and CANDIDATE folders");
  const std::filesystem::path base_dir = positional[0], cand_dir = positional[1];
  // Column names: the folders' last names ("runs/base/" is "base").
  auto name_of = [](const std::filesystem::path& p) {
    const std::filesystem::path n = p.lexically_normal();
    return (n.has_filename() ? n : n.parent_path()).filename().string();
  };
  std::string bl = name_of(base_dir), cl = name_of(cand_dir);
  if (have_labels) SplitLabels(labels, &bl, &cl);
  const bool base_set = IsResultsSet(base_dir), cand_set = IsResultsSet(cand_dir);
  if (base_set != cand_set)
    throw InputError(base_set ? base_dir : cand_dir,
                     "is a set of runs (a folder of results folders) but " +
                         (base_set ? cand_dir : base_dir).string() +
                         " is not: compare a set with a set, or a run with a run");
  if (base_set) {
    const SetCompareResult result = CompareResultSets(base_dir, cand_dir, options);
    if (markdown) {
      std::printf("%s", FormatSetCompareMarkdown(result, bl, cl, !all_joints).c_str());
      for (const std::string& w : result.warnings)
        std::fprintf(stderr, "mkpose compare: warning: %s\n", w.c_str());
    } else {
      // The pair-by-pair tables are made first: a --show that matches nothing
      // is an error before anything is printed.
      const std::string pairs = FormatSetFigurePairs(result, show, bl, cl);
      std::printf("%s%s", FormatSetCompareText(result, bl, cl).c_str(), pairs.c_str());
    }
    return result.regression ? 1 : 0;
  }
  if (!show.empty())
    throw UsageError("--show is for sets of runs (folders of results folders)");
  const ResultsFolder base = ReadResultsFolder(base_dir, ResultsNeed::kTables);
  const ResultsFolder cand = ReadResultsFolder(cand_dir, ResultsNeed::kTables);
  const CompareResult result = CompareResults(base, cand, options);
  if (markdown) {
    std::printf("%s", FormatCompareMarkdown(result, bl, cl, !all_joints).c_str());
  } else {
    std::printf("%s", FormatCompareText(result, bl, cl).c_str());
  }
  for (const std::string& w : result.warnings)
    if (markdown) std::fprintf(stderr, "mkpose compare: warning: %s\n", w.c_str());
  return result.regression ? 1 : 0;
}

}  // namespace mkpose
