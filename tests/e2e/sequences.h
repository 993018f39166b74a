// Synthetic sequences and pipeline runs for the end-to-end tests, generated
// once into the build tree's test data folder and reused (a file lock keeps
// concurrent ctest processes from writing the same sequence twice).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mkpose/eval/json.h"
#include "mkpose/io/sequence.h"

namespace mkpose::testing {

// The sequence <scenario> of `seconds` with `seed` (foreground_only: the
// merged-cloud kind), generated when absent.
std::filesystem::path SyntheticSequence(const std::string& scenario, double seconds,
                                        int seed = 1, bool foreground_only = false);

// A sequence that only one test reads, once: generated into a folder of the
// running test's own and removed when this goes out of scope. (The cache above
// keeps each of its sequences, 140-430 MB apiece; one-off sequences kept there
// would fill the disk of a CI machine.)
class TemporarySequence {
 public:
  TemporarySequence(const std::string& scenario, double seconds, int seed = 1);
  ~TemporarySequence();
  TemporarySequence(const TemporarySequence&) = delete;
  TemporarySequence& operator=(const TemporarySequence&) = delete;
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

// Runs the pipeline in-process into a fresh results folder `name`, under a
// folder of the running test's own (so that tests run at once never share
// one), with the options `sets` ("key=value") and returns the folder.
std::filesystem::path RunPipeline(const std::filesystem::path& sequence, const std::string& name,
                                  const std::vector<std::string>& sets = {}, int threads = 2);

// The sequence's calibration/kinect<k>.yml, k = 0 .. info.kinects - 1.
std::vector<KinectCalibration> ReadKinectCalibrations(
    const std::filesystem::path& sequence, const SequenceInfo& info);

std::string ReadFile(const std::filesystem::path& file);
// A CSV file as rows of cells (header included).
std::vector<std::vector<std::string>> ReadCsv(const std::filesystem::path& file);
// Column index of `name` in a header row, -1 when absent.
int Column(const std::vector<std::string>& header, const std::string& name);

// Runs `mkpose <args>`; returns the exit status and puts stdout+stderr in *output.
int RunMkpose(const std::string& args, std::string* output);

}  // namespace mkpose::testing
