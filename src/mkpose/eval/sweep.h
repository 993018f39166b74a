// Parameter sweeps (`mkpose sweep`): the cartesian product of option grids,
// each point one `mkpose run` child process (N at a time), resumable, merged
// into one sweep.csv; or emitted as job lines for another engine (GNU
// parallel, a Slurm array) and collected afterwards.
//
// Several sequences (seeds of a scenario, takes of a dataset): each point runs
// on each, and the table gives each figure's mean over them. Figures of the
// contact scenarios move by +-10 points from seed to seed, so a single
// sequence can pick a setting by chance.
//
// Layout of a sweep folder DIR:
//   DIR/sweep.json          the grid, sequences and runner (resume and --collect read it)
//   DIR/points/<id>/        one results folder per point (docs/RESULTS.md); with
//   DIR/points/<id>-s<k>/   several sequences, one per point and sequence k (from 0)
//   DIR/points/<run>.log    the child's stdout and stderr (--jobs runs)
//   DIR/sweep.csv           one row per point, in grid order (figures: the mean
//                           over the sequences that have them)
//   DIR/sweep_runs.csv      several sequences only: one row per point and sequence
//   DIR/best.txt            the best point by the chosen figure (with several
//                           sequences: against the first point, sign test)
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mkpose/eval/json.h"

namespace mkpose {

struct GridAxis {
  std::string key;                  // a dotted option name
  std::vector<std::string> values;  // as given, or the expanded range
};

// "key=v1,v2,..." or "key=a:b:step" (a, a+step, ... up to b inclusive).
// Throws UsageError naming the spec when it does not parse.
GridAxis ParseGridSpec(const std::string& spec);

struct SweepPoint {
  int index = 0;
  std::string id;  // zero-padded index: the folder name under points/
  std::vector<std::pair<std::string, std::string>> settings;  // in axis order
};

// The cartesian product, first axis slowest (like nested loops in the order
// the --grid options were given). Throws UsageError on a repeated key.
std::vector<SweepPoint> ExpandGrid(const std::vector<GridAxis>& axes);

// The headline figures of sweep.csv, after the point id and the varied options.
const std::vector<std::string>& SweepFigures();

struct SweepOptions {
  // The command that runs one point, before its arguments; the mkpose command
  // uses {"<its own absolute path>", "run"}; tests inject a fake runner.
  std::vector<std::string> runner = {};
  // The sequence folders (made absolute): one or more, each run with every
  // point.
  std::vector<std::string> sequences = {};
  // The sweep folder.
  std::filesystem::path out_dir = "";
  // Child processes at a time (2 = both cores of the reference machine).
  int jobs = 2;
  // --threads of each child: points run in parallel, each single-threaded.
  int threads_per_point = 1;
  // Arguments every point gets after its --set options (fixed --set, --until).
  std::vector<std::string> extra_args = {};
  // The figure that names the best point, optionally ":min" or ":max";
  // default direction from compare's FigureTraits.
  std::string best_figure = "error_vicon_m.median";
  // Redraw a progress line on a terminal.
  bool progress = true;

  bool Check(std::string* why) const;
};

struct SweepRow {
  SweepPoint point;
  std::vector<Json> summaries;  // the point's summary.json on each sequence
};

// One point on one sequence: its results folder is DIR/points/<folder>.
struct SweepRun {
  size_t point = 0, sequence = 0;
  std::string folder;  // <id> with one sequence, <id>-s<k> with several
};
// Point-major: every sequence of point 0, then of point 1, ...
std::vector<SweepRun> SweepRuns(const std::vector<SweepPoint>& points, size_t sequences);

// The mean over the row's sequences of a summary.json figure (dotted name),
// over those where it is a number; NaN when none. min/max when not null.
double MeanFigure(const SweepRow& row, const std::string& figure, double* min = nullptr,
                  double* max = nullptr);

struct SweepResult {
  std::vector<SweepRow> rows;  // grid order
  int ran = 0, skipped = 0;
  int best = -1;          // index into rows; -1 when no point has the figure
  std::string best_text;  // one line naming the best point
};

// The argv of one point's run on sequence `sequence` (an index into
// options.sequences).
std::vector<std::string> PointCommand(const SweepOptions& options,
                                      const SweepPoint& point, size_t sequence = 0);

// Runs every unfinished point (finished: a complete results folder exists),
// `jobs` at a time; writes sweep.json, sweep.csv and best.txt. A child that
// fails stops the sweep: the others are terminated and an OptionError carries
// the point, its exit status and the end of its log.
SweepResult RunSweepGrid(const SweepOptions& options, const std::vector<GridAxis>& axes);

// Writes DIR/sweep.json and one shell-quoted command line per unfinished
// point to `job_file` (absolute paths); returns the number of lines.
int EmitSweepJobs(const SweepOptions& options, const std::vector<GridAxis>& axes,
                  const std::filesystem::path& job_file);

// Merges the points' results folders of DIR (its sweep.json says which) into
// DIR/sweep.csv and best.txt. InputError listing the points without a
// complete results folder.
SweepResult CollectSweep(const std::filesystem::path& dir,
                         const std::string& best_figure);

// Single-quotes a word for a POSIX shell when it needs it.
std::string ShellQuote(const std::string& word);

}  // namespace mkpose
