// The report of a results folder (`mkpose report RESULTS`): the tables a
// person reads, in the paper's terms and beside the paper's figures (sec. 3),
// printed and written to report.md; the plots are drawn by scripts/plots.py
// (matplotlib) into plots/.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mkpose/eval/results_io.h"

namespace mkpose {

// A table rendered as fixed-width text (stdout) or markdown (report.md).
struct ReportTable {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
std::string RenderText(const ReportTable& table);
std::string RenderMarkdown(const ReportTable& table);  // no ### line for an empty title

// summary.json's graph.invalid_by_contact (`graph`: the graph block) as a
// table: the contacts with the most naive invalid edges (up to `max_rows`),
// the rest summed in one row; no rows when the block has none.
ReportTable ContactTable(const Json& graph, size_t max_rows = 10);

// The tables of a results folder, in report order: headline vs the paper,
// frame-set outcomes, per joint, latency per stage, graph and labels (when
// MVS ran). Missing optional files leave their table out.
std::vector<ReportTable> ReportTables(const ResultsFolder& results);

// One line per plot that scripts/plots.py wrote or skipped.
struct PlotNotes {
  std::vector<std::string> written;  // file names under plots/
  std::vector<std::string> skipped;  // "graph.png: no views/ folder"
  std::string error;                 // non-empty when plots.py failed
};

// report.md: the tables and the plots (links to those written, a note for the
// skipped ones).
std::string ReportMarkdown(const ResultsFolder& results, const PlotNotes& plots);

struct PlotOptions {
  // The Python interpreter; "" = $MKPOSE_PYTHON, else /usr/bin/python3 (Debian's,
  // which python3-matplotlib installs into), else python3 on PATH.
  std::string python = "";
  // The folder holding plots.py; "" = FindScriptsDir().
  std::string scripts_dir = "";
};

// Where scripts/plots.py is: $MKPOSE_SCRIPTS_DIR; else <dir of the running
// binary>/../../scripts (a build dir inside the source tree: build-x/bin/mkpose);
// else <dir of the binary>/../share/mkpose/scripts (installed); else the source
// tree this library was built from. InputError listing the places tried.
std::filesystem::path FindScriptsDir();

// Runs plots.py on the folder (writes RESULTS/plots/*.png) and parses its
// "wrote NAME" / "skip NAME: why" lines. InputError when Python or
// matplotlib is missing; a failing plot is returned in `error`.
PlotNotes DrawPlots(const std::filesystem::path& results_dir, const PlotOptions& options);

// The notes of the plots already present (for --no-plots).
PlotNotes ExistingPlots(const std::filesystem::path& results_dir);

}  // namespace mkpose
