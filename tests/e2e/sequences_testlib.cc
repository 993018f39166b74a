#include "sequences.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "mkpose/eval/run_sequence.h"
#include "mkpose/synth/synth.h"
#include "mkpose/util/log.h"

namespace mkpose::testing {

namespace fs = std::filesystem;

namespace {
class FileLock {
 public:
  explicit FileLock(const fs::path& file) : fd_(open(file.c_str(), O_CREAT | O_RDWR, 0644)) {
    if (fd_ >= 0) flock(fd_, LOCK_EX);
  }
  ~FileLock() {
    if (fd_ >= 0) {
      flock(fd_, LOCK_UN);
      close(fd_);
    }
  }

 private:
  int fd_;
};

// FNV-1a of the generator's library: a cached sequence made by another
// version of the generator is made again (the cache is keyed by name only).
std::string GeneratorFingerprint() {
  static const std::string fingerprint = [] {
    std::ifstream in(MKPOSE_SYNTH_LIBRARY, std::ios::binary);
    uint64_t h = 1469598103934665603ull;
    char buf[1 << 16];
    while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
      for (std::streamsize i = 0; i < in.gcount(); ++i) {
        h ^= static_cast<unsigned char>(buf[i]);
        h *= 1099511628211ull;
      }
      if (!in) break;
    }
    return std::to_string(h);
  }();
  return fingerprint;
}
}  // namespace

namespace {
// "<scenario>-<seconds>s-seed<seed>[-fg]".
std::string SequenceName(const std::string& scenario, double seconds, int seed,
                         bool foreground_only) {
  char name[256];
  std::snprintf(name, sizeof(name), "%s-%.2fs-seed%d%s", scenario.c_str(), seconds, seed,
                foreground_only ? "-fg" : "");
  return name;
}

void Generate(const std::string& scenario, double seconds, int seed, bool foreground_only,
              const fs::path& dir) {
  SetQuiet(true);
  SynthOptions o;
  o.scenario = scenario;
  o.seconds = seconds;
  o.seed = seed;
  o.foreground_only = foreground_only;
  WriteSequence(o, dir);
}
}  // namespace

fs::path SyntheticSequence(const std::string& scenario, double seconds, int seed,
                           bool foreground_only) {
  const fs::path root = fs::path(MKPOSE_TEST_DATA_DIR) / "sequences";
  fs::create_directories(root);
  const std::string name = SequenceName(scenario, seconds, seed, foreground_only);
  const fs::path dir = root / name;
  FileLock lock(root / (name + ".lock"));
  const fs::path stamp = root / (name + ".generator");
  const std::string fingerprint = GeneratorFingerprint();
  if (fs::exists(dir / "sequence.yml") && ReadFile(stamp) == fingerprint) return dir;
  fs::remove_all(dir);
  fs::remove(stamp);
  Generate(scenario, seconds, seed, foreground_only, dir);
  std::ofstream(stamp, std::ios::binary) << fingerprint;
  return dir;
}

namespace {
// The running test's full name as a folder name ("" outside a test): ctest -j
// runs two tests at once, and two tests that run the same pipeline (both of
// SelfContact's and the issue figures' RunBoth on hand_on_hip) must not
// remove each other's results folder while the other is writing or reading it.
std::string RunningTestFolder() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  if (info == nullptr) return "";
  std::string s = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_') c = '_';
  return s;
}
}  // namespace

TemporarySequence::TemporarySequence(const std::string& scenario, double seconds,
                                     int seed) {
  dir_ = fs::path(MKPOSE_TEST_DATA_DIR) / "temporary_sequences" / RunningTestFolder() /
         SequenceName(scenario, seconds, seed, false);
  fs::remove_all(dir_);
  fs::create_directories(dir_.parent_path());
  Generate(scenario, seconds, seed, false, dir_);
}

TemporarySequence::~TemporarySequence() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

fs::path RunPipeline(const fs::path& sequence, const std::string& name,
                     const std::vector<std::string>& sets, int threads) {
  const fs::path out = fs::path(MKPOSE_TEST_DATA_DIR) / "runs" / RunningTestFolder() / name;
  fs::create_directories(out.parent_path());
  fs::remove_all(out);
  SetQuiet(true);
  PipelineOptions options;
  options.threads = threads;
  for (const auto& s : sets) options.registry().SetAssignment(s);
  RunOptions run;
  run.progress = false;
  RunSequence(sequence, out, options, run);
  return out;
}

std::vector<KinectCalibration> ReadKinectCalibrations(const fs::path& sequence,
                                                      const SequenceInfo& info) {
  std::vector<KinectCalibration> cals;
  for (int k = 0; k < info.kinects; ++k)
    cals.push_back(ReadKinectCalibration(
        sequence / "calibration" / ("kinect" + std::to_string(k) + ".yml"), info));
  return cals;
}

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(ReadFile(file));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(std::move(cells));
  }
  return rows;
}

int Column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

int RunMkpose(const std::string& args, std::string* output) {
  const std::string cmd = std::string(MKPOSE_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buf;
  output->clear();
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) output->append(buf.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace mkpose::testing
