// The mkpose subcommands: each is a function taking its own argv (argv[0] is the
// command name) and returning the exit status: 0 success, 1 bad input or a
// failed check, 2 usage error. Errors are thrown as mkpose::InputError,
// OptionError or UsageError and turned into a message by main().
#pragma once

#include <string>
#include <vector>

namespace mkpose {

struct Command {
  const char* name;
  const char* summary;  // one line for `mkpose --help`
  int (*run)(int argc, char** argv);
};

// Simple argument scanning shared by the subcommands.
class Args {
 public:
  Args(int argc, char** argv, std::string usage);
  // True (and consumes it) when the next argument is `flag`.
  bool Flag(const std::string& flag);
  // "--key value" or "--key=value"; returns false when absent.
  bool Value(const std::string& key, std::string* value);
  // All occurrences of "--key value".
  std::vector<std::string> Values(const std::string& key);
  // Remaining positional arguments; throws UsageError on an unknown "--option".
  std::vector<std::string> Positional();
  bool HelpRequested() const { return help_; }
  const std::string& usage() const { return usage_; }

 private:
  std::vector<std::string> args_;
  std::vector<bool> used_;
  std::string usage_;
  bool help_ = false;
};

class OptionRegistry;
struct RunOptions;
// mkpose run's eval.* options (RunOptions) in `registry`, with their check:
// what run takes, and what sweep checks each grid point against.
void AddRunOptions(OptionRegistry* registry, RunOptions* run_options);

// "--labels A,B" of compare and report: the two column names, or UsageError
// naming the option when the text is not exactly two names.
void SplitLabels(const std::string& labels, std::string* a, std::string* b);

int RunInfo(int argc, char** argv);
int RunSynth(int argc, char** argv);
int RunRun(int argc, char** argv);
int RunReport(int argc, char** argv);
int RunCompare(int argc, char** argv);
int RunSweep(int argc, char** argv);

}  // namespace mkpose
