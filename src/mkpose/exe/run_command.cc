// mkpose run SEQUENCE --out DIR [--set key=value ...] [--threads N] [--until STAGE]
#include <cstdio>
#include <thread>

#include "mkpose/eval/run_sequence.h"
#include "mkpose/exe/command.h"
#include "mkpose/util/error.h"
#include "mkpose/util/log.h"

namespace mkpose {

namespace {
const char kUsage[] =
    "usage: mkpose run SEQUENCE --out DIR [--set key=value ...] [--threads N]\n"
    "                  [--until STAGE] [--overwrite] [--quiet] [--list-options]\n"
    "\n"
    "Runs the whole pipeline of the paper over SEQUENCE in one deterministic pass and\n"
    "writes the results folder DIR (config.yml, joints.csv, frames.csv, postures.csv,\n"
    "latency.csv, graph.csv, labels.csv, segments.csv, landmarks.csv, summary.json,\n"
    "report.md, views/). Prints the per-joint table.\n"
    "\n"
    "  --out DIR          results folder (must not exist or be empty, unless "
    "--overwrite)\n"
    "  --set key=value    any option by its dotted name (see --list-options); "
    "repeatable\n"
    "  --threads N        worker threads (default: the number of cores); results are\n"
    "                     byte-identical for any N\n"
    "  --until STAGE      stop after STAGE: decode, background, foreground, voxel,\n"
    "                     cluster, blobs, posture (default: all)\n"
    "  --overwrite        replace an existing results folder (only one mkpose run wrote)\n"
    "  --quiet            no progress display\n"
    "  --list-options     print every option with its default and exit\n";
}  // namespace

int RunRun(int argc, char** argv) {
  Args args(argc, argv, kUsage);
  if (args.HelpRequested()) {
    std::printf("%s", kUsage);
    return 0;
  }
  PipelineOptions options;
  RunOptions run_options;
  OptionRegistry& registry = options.registry();
  AddRunOptions(&registry, &run_options);
  if (args.Flag("--list-options")) {
    std::printf("%s", registry.ValidNames().c_str());
    return 0;
  }
  std::string out, threads, until;
  if (!args.Value("--out", &out)) throw UsageError("--out DIR is required");
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  options.threads = static_cast<int>(cores);
  if (args.Value("--threads", &threads)) {
    char* end = nullptr;
    const long t = std::strtol(threads.c_str(), &end, 10);
    if (threads.empty() || *end != '\0' || t < 1 || t > 256)
      throw OptionError("--threads = '" + threads + "' must be an integer in 1..256");
    options.threads = static_cast<int>(t);
  }
  if (args.Value("--until", &until)) {
    static const char* kStages[] = {"decode", "background", "foreground", "voxel",
                                    "cluster", "blobs", "posture", "all"};
    bool ok = false;
    for (const char* s : kStages) ok = ok || until == s;
    if (!ok)
      throw OptionError("--until = '" + until +
                        "' must be one of decode, background, foreground, voxel, cluster, "
                        "blobs, posture, all");
    options.until = until;
  }
  run_options.overwrite = args.Flag("--overwrite");
  const bool quiet = args.Flag("--quiet");
  for (const std::string& a : args.Values("--set")) registry.SetAssignment(a);
  const std::vector<std::string> positional = args.Positional();
  if (positional.size() != 1) throw UsageError("expected exactly one SEQUENCE folder");
  if (quiet) SetQuiet(true);
  run_options.progress = !quiet;
  const RunSummary summary = RunSequence(positional[0], out, options, run_options);
  std::printf("%s", summary.table.c_str());
  std::printf("%lld frame sets in %.1f s (%.1f frame sets/s); results in %s\n",
              static_cast<long long>(summary.frame_sets), summary.wall_seconds,
              summary.wall_seconds > 0 ? summary.frame_sets / summary.wall_seconds : 0.0,
              out.c_str());
  return 0;
}

}  // namespace mkpose
