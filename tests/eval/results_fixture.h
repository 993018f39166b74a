// Writes complete, valid results folders (docs/RESULTS.md) with known numbers,
// so that report/compare/sweep tests assert behaviour before `mkpose run` exists.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace mkpose {
namespace testing {

struct FixtureSpec {
  std::string sequence_name = "tpose";
  std::string sequence = "/data/sequences/tpose";
  std::vector<std::string> subjects = {"Worker1"};
  int frame_sets = 20;
  // Every joint's Vicon error is base_error_m + 0.001 * joint id (+ 0.01 per
  // further subject); the headline median is the All row's median.
  double base_error_m = 0.140;
  double p90_extra_m = 0.030;  // p90 = median + this
  int frame_sets_with_posture = 19;
  int frame_sets_lost = 0;
  double fps = 8.0;
  double latency_median_ms = 500.0;
  bool truth = true;
  bool mvs = true;
  double fewer_edges_pct = 24.0;
  double invalid_refined_pct = 3.0;
  double unambiguous_pct = 61.0;
  double tie_pct = 13.0;
  // summary.json's landmarks block (LHand and LElbow only) when used_pct >= 0:
  // both used this often, LHand on its own hand on_truth_pct of it, LElbow's
  // ring ring_truth_m from its truth joint (median; p90 + 0.01).
  double landmark_used_pct = -1;
  double on_truth_pct = 95.0;
  double ring_truth_m = 0.015;
  bool views = false;  // views/ with points, edges, skeleton, overlay_k0 (+ a PNG)
  std::vector<std::pair<std::string, std::string>> options = {
      {"cloud.voxel.leaf_size_m", "0.03"}, {"mvs.enabled", "true"}};
};

// Writes a complete folder `dir` (created; replaced when present).
void WriteFixtureResults(const std::filesystem::path& dir, const FixtureSpec& spec);

// A fresh scratch directory under MKPOSE_TEST_DATA_DIR named after the test.
std::filesystem::path ScratchDir(const std::string& name);

}  // namespace testing
}  // namespace mkpose
