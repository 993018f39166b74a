// mkpose: one binary, subcommands dispatched from a table.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "mkpose/exe/command.h"
#include "mkpose/util/error.h"
#include "mkpose/util/interrupt.h"

namespace {

const mkpose::Command kCommands[] = {
#ifdef MKPOSE_HAVE_INFO
    {"info", "validate a sequence and summarise it", mkpose::RunInfo},
#endif
#ifdef MKPOSE_HAVE_SYNTH
    {"synth", "write a synthetic sequence", mkpose::RunSynth},
#endif
#ifdef MKPOSE_HAVE_RUN
    {"run", "run the pipeline on a sequence and write a results folder", mkpose::RunRun},
    {"report", "print a results folder's tables again and draw its plots", mkpose::RunReport},
    {"compare", "compare two results folders; exit 1 on a regression", mkpose::RunCompare},
    {"sweep", "run a parameter grid and write one table", mkpose::RunSweep},
#endif
};

void PrintUsage(FILE* out) {
  std::fprintf(out,
               "usage: mkpose <command> [options]\n"
               "       mkpose <command> --help\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  // Over a file size limit (ulimit -f) the kernel would kill the process with
  // SIGXFSZ, leaving DIR.partial/ behind; ignored, the write fails with EFBIG
  // like one on a full disk, and the writers report it and clean up.
  std::signal(SIGXFSZ, SIG_IGN);
#if defined(__GLIBC__)
  // Each frame set's buffers (decoded depth and colour images, ~1 MB each)
  // are freed and allocated again every frame set, often by the other thread.
  // With glibc's defaults that thread's arena was trimmed back to the kernel
  // after each frame set and its pages faulted in again: `mkpose run --until
  // decode --threads 2` of a 6 s tpose took 4.0 s (344k page faults, 1.9 s in
  // the kernel), and 1.5 s with one thread, against 1.0 s (25k) with these two
  // settings; the full pass is the same within noise (2.37-2.39 s against
  // 2.42-2.50 s), its peak memory ~5 MB higher (bench/README.md). Blocks below
  // 32 MB come from the heap, and up to 64 MB free at a heap's top stays there.
  // The trim threshold alone is worse: it turns the dynamic mmap threshold
  // off (10 s).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
  if (argc < 2) {
    PrintUsage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("mkpose %s\n", MKPOSE_VERSION_STRING);
    return 0;
  }
  // The long passes that write a folder stop cleanly on Ctrl-C (they check
  // between frame sets); the others keep the default, stopping at once.
  if (name == "run" || name == "synth" || name == "sweep")
    mkpose::InstallInterruptHandlers();
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const mkpose::Interrupted&) {
      std::fprintf(stderr, "mkpose %s: interrupted; nothing half-written is left\n",
                   c.name);
      return 128 + mkpose::InterruptSignal();
    } catch (const mkpose::UsageError& e) {
      std::fprintf(stderr, "mkpose %s: %s\n(see mkpose %s --help)\n", c.name, e.what(), c.name);
      return 2;
    } catch (const mkpose::InputError& e) {
      std::fprintf(stderr, "mkpose %s: error: %s\n", c.name, e.what());
      return 1;
    } catch (const mkpose::OptionError& e) {
      std::fprintf(stderr, "mkpose %s: error: %s\n", c.name, e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mkpose %s: error: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "mkpose: unknown command '%s'\n", name.c_str());
  PrintUsage(stderr);
  return 2;
}
