#include <cstring>

#include "mkpose/eval/run_sequence.h"
#include "mkpose/exe/command.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

Args::Args(int argc, char** argv, std::string usage) : usage_(std::move(usage)) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      help_ = true;
      continue;
    }
    args_.emplace_back(argv[i]);
  }
  used_.assign(args_.size(), false);
}

bool Args::Flag(const std::string& flag) {
  bool found = false;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (!used_[i] && args_[i] == flag) {
      used_[i] = true;
      found = true;
    }
  }
  return found;
}

bool Args::Value(const std::string& key, std::string* value) {
  std::vector<std::string> all = Values(key);
  if (all.empty()) return false;
  *value = all.back();
  return true;
}

void AddRunOptions(OptionRegistry* registry, RunOptions* run_options) {
  run_options->Register(registry, "eval.");
  registry->AddCheck([run_options](std::string* why) { return run_options->Check(why); });
}

void SplitLabels(const std::string& labels, std::string* a, std::string* b) {
  const size_t comma = labels.find(',');
  if (comma == std::string::npos || labels.find(',', comma + 1) != std::string::npos)
    throw UsageError("--labels '" + labels + "' needs two names: A,B");
  *a = labels.substr(0, comma);
  *b = labels.substr(comma + 1);
}

std::vector<std::string> Args::Values(const std::string& key) {
  std::vector<std::string> out;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    if (args_[i] == key) {
      if (i + 1 >= args_.size()) throw UsageError(key + " needs a value");
      used_[i] = used_[i + 1] = true;
      out.push_back(args_[i + 1]);
      ++i;
    } else if (args_[i].rfind(key + "=", 0) == 0) {
      used_[i] = true;
      out.push_back(args_[i].substr(key.size() + 1));
    }
  }
  return out;
}

std::vector<std::string> Args::Positional() {
  std::vector<std::string> out;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    if (args_[i].size() > 1 && args_[i][0] == '-')
      throw UsageError("unknown option " + args_[i]);
    out.push_back(args_[i]);
  }
  return out;
}

}  // namespace mkpose
