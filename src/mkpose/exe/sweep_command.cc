// mkpose sweep SEQUENCE [SEQUENCE ...] --grid key=v1,v2 ... --out DIR [--jobs N] |
//              --collect DIR
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "mkpose/eval/run_sequence.h"
#include "mkpose/eval/sweep.h"
#include "mkpose/exe/command.h"
#include "mkpose/pipeline/processor.h"
#include "mkpose/util/error.h"
#include "mkpose/util/log.h"
#include "mkpose/util/options.h"

namespace fs = std::filesystem;

namespace mkpose {

namespace {
const char kUsage[] =
    "usage: mkpose sweep SEQUENCE [SEQUENCE ...] --grid key=v1,v2,... [--grid "
    "key=a:b:step ...]\n"
    "                    --out DIR"
    " [--jobs N] [--best FIGURE[:min|:max]] [--set key=value ...]\n"
    "                    [--until STAGE] [--emit-jobs FILE] [--quiet]\n"
    "       mkpose sweep --collect DIR [--best FIGURE[:min|:max]]\n"
    "\n"
    "Runs every point of the grid (the cartesian product, first --grid slowest) as\n"
    "`mkpose run SEQUENCE --out DIR/points/<id> --set key=value ... --threads 1`, N at "
    "a\n"
    "time. Resumable: points with a complete results folder are skipped. Writes\n"
    "DIR/sweep.csv (one row per point, grid order: the varied options and the headline\n"
    "figures) and DIR/best.txt (the best point by --best).\n"
    "\n"
    "With several SEQUENCEs (seeds of a scenario, takes of a dataset) each point runs\n"
    "on each, into DIR/points/<id>-s<k>; sweep.csv gives each figure's mean over the\n"
    "sequences, DIR/sweep_runs.csv one row per point and sequence, and --best picks\n"
    "by the mean.\n"
    "\n"
    "  --grid key=v1,v2,...  the values of one option (a dotted name, see\n"
    "  --grid key=a:b:step   mkpose run --list-options); a:b:step includes b\n"
    "  --jobs N              child processes at a time (default: the number of cores)\n"
    "  --best FIGURE         a summary.json figure (default error_vicon_m.median, lower "
    "is\n"
    "                        better); :min or :max sets the direction\n"
    "  --set key=value       an option fixed for every point; --until is passed on too\n"
    "  --emit-jobs FILE      run nothing: write one shell command line per unfinished\n"
    "                        point (absolute paths) for another engine, e.g.\n"
    "                          parallel --will-cite -j8 --sshloginfile hosts < FILE\n"
    "                          sbatch --array=1-$(wc -l < FILE) --wrap \\\n"
    "                            'eval \"$(sed -n ${SLURM_ARRAY_TASK_ID}p FILE)\"'\n"
    "                        then merge with --collect DIR\n"
    "  --collect DIR         merge the points' results folders into DIR/sweep.csv\n"
    "  --runner 'CMD ARGS'   run CMD ARGS SEQUENCE ... instead of this mkpose's `run`\n"
    "                        (a wrapper, or a stand-in in tests)\n"
    "  --quiet               no progress display\n"
    "\n"
    "Exit status: 0 done, 1 a point failed (its error is shown; the sweep stops) or\n"
    "bad input, 2 usage.\n";

int ParseJobs(const std::string& s) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < 1 || v > 1024)
    throw OptionError("--jobs = '" + s + "' must be an integer in 1..1024");
  return static_cast<int>(v);
}

// Every point's options as mkpose run will take them (the fixed --set, then
// the point's settings), checked before the sweep makes its folder or starts
// a run: an unknown key or a value that fails a check names the point, where
// it used to fail in the first run that met it (and its folder then blocked
// the corrected grid as "a different sweep").
void CheckPoints(const std::vector<GridAxis>& axes,
                 const std::vector<std::string>& fixed) {
  for (const SweepPoint& p : ExpandGrid(axes)) {
    PipelineOptions options;
    RunOptions run_options;
    OptionRegistry& registry = options.registry();
    AddRunOptions(&registry, &run_options);
    std::string settings;
    for (const auto& [key, value] : p.settings)
      settings += (settings.empty() ? "" : " ") + key + "=" + value;
    try {
      for (const std::string& s : fixed) registry.SetAssignment(s);
      for (const auto& [key, value] : p.settings) registry.Set(key, value);
      registry.CheckAll();
    } catch (const OptionError& e) {
      throw OptionError("grid point " + p.id + " (" + settings + "): " + e.what());
    }
  }
}

// --best names a figure no point has (a typo, or a block that is null):
// the sweep's tables are written, but the question it was asked has no answer.
void RequireBest(const SweepResult& r, const std::string& figure) {
  if (r.best < 0)
    throw OptionError("--best " + figure +
                      ": no point has this figure (sweep.csv's columns are the figures)");
}

void PrintTable(const fs::path& dir, const SweepResult& r) {
  std::ifstream in(dir / "sweep.csv");
  std::ostringstream s;
  s << in.rdbuf();
  std::printf("%s", s.str().c_str());
  std::printf("%s\nwrote %s (%zu points: %d run, %d already done)\n", r.best_text.c_str(),
              (dir / "sweep.csv").string().c_str(), r.rows.size(), r.ran, r.skipped);
}
}  // namespace

int RunSweep(int argc, char** argv) {
  Args args(argc, argv, kUsage);
  if (args.HelpRequested()) {
    std::printf("%s", kUsage);
    return 0;
  }
  SweepOptions options;
  std::string value;
  if (args.Value("--best", &value)) options.best_figure = value;
  if (args.Flag("--quiet")) {
    SetQuiet(true);
    options.progress = false;
  }
  std::string collect;
  if (args.Value("--collect", &collect)) {
    if (!args.Positional().empty()) throw UsageError("--collect DIR takes no SEQUENCE");
    const SweepResult r = CollectSweep(collect, options.best_figure);
    PrintTable(collect, r);
    RequireBest(r, options.best_figure);
    return 0;
  }
  std::vector<GridAxis> axes;
  for (const std::string& g : args.Values("--grid")) axes.push_back(ParseGridSpec(g));
  if (axes.empty()) throw UsageError("at least one --grid key=values is required");
  std::string out;
  if (!args.Value("--out", &out)) throw UsageError("--out DIR is required");
  options.out_dir = out;
  options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (args.Value("--jobs", &value)) options.jobs = ParseJobs(value);
  for (const std::string& s : args.Values("--set")) {
    const std::string key = s.substr(0, s.find('='));
    for (const GridAxis& a : axes)
      if (a.key == key)
        throw UsageError("--set " + s + ": " + key + " is also a --grid key");
    options.extra_args.push_back("--set");
    options.extra_args.push_back(s);
  }
  if (args.Value("--until", &value)) {
    options.extra_args.push_back("--until");
    options.extra_args.push_back(value);
  }
  std::string emit;
  const bool emitting = args.Value("--emit-jobs", &emit);
  std::string runner;
  if (args.Value("--runner", &runner)) {
    std::istringstream words(runner);
    for (std::string w; words >> w;) options.runner.push_back(w);
    if (options.runner.empty()) throw UsageError("--runner needs a command");
  } else {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec)
      throw OptionError("cannot find this binary (/proc/self/exe): " + ec.message());
    options.runner = {self.string(), "run"};
  }
  const std::vector<std::string> positional = args.Positional();
  if (positional.empty()) throw UsageError("expected at least one SEQUENCE folder");
  for (const std::string& p : positional) {
    if (!fs::is_directory(p)) throw InputError(p, "no such sequence folder");
    const std::string absolute = fs::absolute(p).lexically_normal().string();
    for (const std::string& q : options.sequences)
      if (q == absolute) throw UsageError("the SEQUENCE " + p + " is given twice");
    options.sequences.push_back(absolute);
  }

  if (runner.empty()) {  // mkpose run itself: its options are known here
    std::vector<std::string> fixed;
    for (size_t i = 0; i + 1 < options.extra_args.size(); ++i)
      if (options.extra_args[i] == "--set") fixed.push_back(options.extra_args[i + 1]);
    CheckPoints(axes, fixed);
  }
  if (emitting) {
    const int lines = EmitSweepJobs(options, axes, emit);
    std::printf(
        "wrote %d job lines to %s; when they are done: mkpose sweep --collect %s\n",
        lines, emit.c_str(), ShellQuote(options.out_dir.string()).c_str());
    return 0;
  }
  const SweepResult r = RunSweepGrid(options, axes);
  PrintTable(options.out_dir, r);
  RequireBest(r, options.best_figure);
  return 0;
}

}  // namespace mkpose
