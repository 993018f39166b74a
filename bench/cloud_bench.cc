// The front end of one frame set (issue 4): background update to tracked
// blobs, four Kinects at 640x480, on the hand-made scene of the cloud tests (a
// person in the T-pose beside a table and a cabinet). The clustering and the
// voxel grid are measured beside PCL's on the same cloud.
#include <benchmark/benchmark.h>

#include <random>

#include "mkpose/cloud/blobs.h"
#include "mkpose/cloud/cluster.h"
#include "mkpose/cloud/foreground.h"
#include "mkpose/cloud/voxel.h"
// The scene renderer of the tests (not part of any library).
#include "scene_testlib.h"

namespace mkpose {
namespace {

constexpr int kWarmup = 32;  // frame sets before the background is initialised
constexpr int kCycle = 8;    // frame sets the benchmarks loop over

struct Fixture {
  std::vector<KinectCalibration> rig = testing::MakeTestRig(640, 480);
  std::vector<std::vector<ImageF>> frames;  // [frame][view]
  Cloud cloud, down;
  Clusters clusters;
  Fixture() {
    std::mt19937 rng(1);
    ImageU8 labels;
    for (int f = 0; f < kWarmup + kCycle; ++f) {
      const testing::TestScene scene = testing::MakeScenario("tpose", f);
      frames.emplace_back(rig.size());
      for (size_t k = 0; k < rig.size(); ++k)
        testing::RenderView(scene, rig[k], {}, &rng, &frames.back()[k], &labels);
    }
    MultiViewForeground fg(ForegroundOptions(), rig);
    for (int f = 0; f < kWarmup + kCycle; ++f) fg.Process(Views(f), &cloud);
    VoxelGrid(VoxelGridOptions{}).Filter(cloud, &down);
    EuclideanClusterer(ClusterOptions{}).Extract(down.xyz, &clusters);
  }
  std::vector<const ImageF*> Views(int f) const {
    std::vector<const ImageF*> v;
    for (const ImageF& d : frames[f]) v.push_back(&d);
    return v;
  }
};

}  // namespace

Fixture& Data() {
  static Fixture* f = new Fixture();
  return *f;
}

namespace {

// A foreground stage whose background is initialised on the warm-up frames.
MultiViewForeground WarmStage(const ForegroundOptions& o) {
  MultiViewForeground fg(o, Data().rig);
  Cloud c;
  for (int f = 0; f < kWarmup; ++f) fg.Process(Data().Views(f), &c);
  return fg;
}

// Arg: BackgroundOptions::vector_pass (1 the default, 0 the per-pixel reference).
void BM_Background(benchmark::State& state) {
  Fixture& d = Data();
  std::vector<MinimumBackground> models;
  BackgroundOptions options;
  options.vector_pass = state.range(0) == 1;
  for (const auto& k : d.rig) models.emplace_back(options, k);
  ImageU8 mask;
  for (int f = 0; f < kWarmup; ++f)
    for (size_t k = 0; k < models.size(); ++k) models[k].Apply(d.frames[f][k], &mask);
  int f = 0;
  for (auto _ : state) {
    const int i = kWarmup + (f++ % kCycle);
    for (size_t k = 0; k < models.size(); ++k) models[k].Apply(d.frames[i][k], &mask);
    benchmark::DoNotOptimize(mask.data.data());
  }
  state.counters["pixels"] = 4.0 * 640 * 480;
  int64_t vector_pixels = 0;
  for (const auto& m : models) vector_pixels += m.last_vector_pixels();
  state.counters["vector_pixels"] = static_cast<double>(vector_pixels);
}
BENCHMARK(BM_Background)->ArgName("vector_pass")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_Foreground(benchmark::State& state) {
  ForegroundOptions o;
  o.cross_view = state.range(0) != 0;
  MultiViewForeground fg = WarmStage(o);
  Cloud cloud;
  int f = 0;
  for (auto _ : state) fg.Process(Data().Views(kWarmup + (f++ % kCycle)), &cloud);
  state.counters["points"] = static_cast<double>(cloud.size());
}
BENCHMARK(BM_Foreground)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("cross_view")
    ->Unit(benchmark::kMillisecond);

void BM_VoxelGrid(benchmark::State& state) {
  VoxelGrid grid(VoxelGridOptions{});
  Cloud out;
  std::vector<int> source;
  for (auto _ : state) grid.Filter(Data().cloud, &out, &source);
  state.counters["points_in"] = static_cast<double>(Data().cloud.size());
  state.counters["voxels"] = static_cast<double>(out.size());
}
BENCHMARK(BM_VoxelGrid)->Unit(benchmark::kMillisecond);

void BM_VoxelGridPcl(benchmark::State& state) {
  Cloud out;
  std::vector<int> source;
  for (auto _ : state) VoxelGridPcl(Data().cloud, 0.03, &out, &source);
  state.counters["points_in"] = static_cast<double>(Data().cloud.size());
  state.counters["voxels"] = static_cast<double>(out.size());
}
BENCHMARK(BM_VoxelGridPcl)->Unit(benchmark::kMillisecond);

void BM_Cluster(benchmark::State& state) {
  EuclideanClusterer c(ClusterOptions{});
  Clusters out;
  for (auto _ : state) c.Extract(Data().down.xyz, &out);
  state.counters["points"] = static_cast<double>(Data().down.size());
  state.counters["clusters"] = static_cast<double>(out.size());
}
BENCHMARK(BM_Cluster)->Unit(benchmark::kMillisecond);

void BM_ClusterPcl(benchmark::State& state) {
  Clusters out;
  for (auto _ : state) out = EuclideanClustersPcl(Data().down.xyz, ClusterOptions{});
  state.counters["points"] = static_cast<double>(Data().down.size());
  state.counters["clusters"] = static_cast<double>(out.size());
}
BENCHMARK(BM_ClusterPcl)->Unit(benchmark::kMillisecond);

void BM_BlobFeatures(benchmark::State& state) {
  const bool hull = state.range(0) != 0;
  for (auto _ : state)
    for (const auto& c : Data().clusters)
      benchmark::DoNotOptimize(ComputeBlobFeatures(Data().down.xyz, c, hull));
  state.counters["clusters"] = static_cast<double>(Data().clusters.size());
  state.counters["points"] =
      static_cast<double>(Data().clusters.empty() ? 0 : Data().clusters[0].size());
}
BENCHMARK(BM_BlobFeatures)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("hull")
    ->Unit(benchmark::kMillisecond);

// The whole front end of one frame set: background update to tracked blobs.
void BM_FrontEnd(benchmark::State& state) {
  MultiViewForeground fg = WarmStage(ForegroundOptions());
  VoxelGrid grid(VoxelGridOptions{});
  EuclideanClusterer clusterer(ClusterOptions{});
  BlobTracker tracker(BlobTrackerOptions{});
  Cloud cloud, down;
  std::vector<int> source;
  Clusters clusters;
  int f = 0, humans = 0;
  for (auto _ : state) {
    fg.Process(Data().Views(kWarmup + (f++ % kCycle)), &cloud);
    grid.Filter(cloud, &down, &source);
    clusterer.Extract(down.xyz, &clusters);
    tracker.Update(down.xyz, clusters);
    humans = tracker.num_humans();
  }
  state.counters["foreground_points"] = static_cast<double>(cloud.size());
  state.counters["voxels"] = static_cast<double>(down.size());
  state.counters["clusters"] = static_cast<double>(clusters.size());
  state.counters["humans"] = humans;
}
BENCHMARK(BM_FrontEnd)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mkpose

// The scene is rendered before any benchmark runs, so that no timing holds it.
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  mkpose::Data();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
