// The posture step of sec. 2 on one human blob: the eq. (1) fit alone, and
// PostureTracker::Update (AGEX + landmarks + fit) with its sub-stage times as
// counters, tracking a wave of the test body of tests/geodesic.
#include <benchmark/benchmark.h>

#include "../tests/geodesic/test_body_testlib.cc"
#include "mkpose/skeleton/posture_tracker.h"

namespace mkpose {
namespace {

struct Sequence {
  std::vector<test::BodyCloud> frames;  // frame 0: T-pose
  std::vector<Graph> graphs;
};

const Sequence& GetSequence(int spacing_mm) {
  static std::map<int, Sequence> cache;
  auto it = cache.find(spacing_mm);
  if (it != cache.end()) return it->second;
  Sequence s;
  test::TestBodyOptions o;
  o.spacing_m = spacing_mm * 1e-3;
  s.frames.push_back(test::MakeTestBody(test::TPose(1.75, 0.4), o));
  for (int k = 1; k <= 8; ++k)
    s.frames.push_back(test::MakeTestBody(test::Wave(k / 8.0, 1.75, 0.4), o));
  for (int k = 7; k >= 1; --k)
    s.frames.push_back(test::MakeTestBody(test::Wave(k / 8.0, 1.75, 0.4), o));
  for (const auto& f : s.frames)
    s.graphs.push_back(BuildNaiveGraph(f.points, GraphOptions()));
  return cache.emplace(spacing_mm, std::move(s)).first->second;
}

// Update() per frame set over the wave, after a T-pose initialisation
// (untimed). Counters: mean sub-stage ms and LM iterations per fit.
// BM_PostureUpdateSurface: the same with FitOptions::surface_weight 10 and
// landmark_loss_m 0.1 (docs/EXPERIMENTS.md's setting for the blob's surface).
void PostureUpdate(benchmark::State& state, const PostureTrackerOptions& options) {
  const Sequence& s = GetSequence(static_cast<int>(state.range(0)));
  PostureTracker tracker(options);
  tracker.Update(s.frames[0].points, s.graphs[0]);
  size_t k = 1;
  double agex = 0, lm = 0, fit = 0, iterations = 0, n = 0;
  for (auto _ : state) {
    const PostureEstimate e = tracker.Update(s.frames[k].points, s.graphs[k]);
    agex += e.agex_ms, lm += e.landmarks_ms, fit += e.fit_ms,
        iterations += e.fit.iterations;
    ++n;
    k = k + 1 < s.frames.size() ? k + 1 : 1;
  }
  state.counters["points"] = static_cast<double>(s.frames[1].points.size());
  state.counters["agex_ms"] = agex / n;
  state.counters["landmarks_ms"] = lm / n;
  state.counters["fit_ms"] = fit / n;
  state.counters["lm_iterations"] = iterations / n;
}
// The landmark fit: eq. (1) with its temporal and spine pulls, the default
// before the surface term and the wrist pull (2026-12-24). BM_PostureUpdate
// keeps measuring it, so that its figures in bench/README.md stay comparable;
// the settings below start from it. The default fit is
// BM_PostureUpdateSurfaceWrist's (the benchmark passes no MVS labels, so
// FitOptions::surface_labels changes nothing here).
PostureTrackerOptions LandmarkFit() {
  PostureTrackerOptions o;
  o.fit = LandmarkFitOptions();
  return o;
}
void BM_PostureUpdate(benchmark::State& state) { PostureUpdate(state, LandmarkFit()); }
void BM_PostureUpdateSurface(benchmark::State& state) {
  PostureTrackerOptions o = LandmarkFit();
  o.fit.surface_weight = 10;
  o.fit.landmark_loss_m = 0.1;
  PostureUpdate(state, o);
}
// BM_PostureUpdateSurfaceRule: docs/EXPERIMENTS.md's setting for the posture,
// the surface term at 2 with the nearest-surface rule and no landmark loss.
void BM_PostureUpdateSurfaceRule(benchmark::State& state) {
  PostureTrackerOptions o = LandmarkFit();
  o.fit.surface_weight = 2;
  o.fit.surface_rule = "surface";
  PostureUpdate(state, o);
}
// BM_PostureUpdateSurfaceWrist: the surface term at 2 with the `surface` rule
// and the wrist pull at 0.5 (the fit of docs/EXPERIMENTS.md's lowest edge
// figures, and the default fit since 2026-12-24, which also has the MVS
// labels).
void BM_PostureUpdateSurfaceWrist(benchmark::State& state) {
  PostureTrackerOptions o = LandmarkFit();
  o.fit.surface_weight = 2;
  o.fit.surface_rule = "surface";
  o.fit.wrist_straight_weight = 0.5;
  PostureUpdate(state, o);
}

// The whole posture step including the naive graph build (the default fit).
void BM_PostureStepWithGraph(benchmark::State& state) {
  const Sequence& s = GetSequence(static_cast<int>(state.range(0)));
  PostureTracker tracker;
  tracker.Update(s.frames[0].points, s.graphs[0]);
  size_t k = 1;
  for (auto _ : state) {
    const Graph g = BuildNaiveGraph(s.frames[k].points, GraphOptions());
    benchmark::DoNotOptimize(tracker.Update(s.frames[k].points, g));
    k = k + 1 < s.frames.size() ? k + 1 : 1;
  }
  state.counters["points"] = static_cast<double>(s.frames[1].points.size());
}

// T-pose initialisation: two fits (with length scales, then with measured radii).
void BM_PostureInitialise(benchmark::State& state) {
  const Sequence& s = GetSequence(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    PostureTracker tracker;
    benchmark::DoNotOptimize(tracker.Update(s.frames[0].points, s.graphs[0]));
  }
}

// The eq. (1) fit alone: exact landmarks of a posture 0.2 rad away per joint.
void BM_Fit(benchmark::State& state) {
  const BodyDimensions d = DimensionsFromHeight(1.75, ProportionOptions());
  PostureParams truth = RestPosture({0, 0, 0.98}, 0.4);
  for (int p = kDofSpine; p < kNumDof; ++p) truth[p] = 0.2 * ((p % 3) - 1);
  const ModelPose want = ForwardKinematics(d, truth);
  LandmarkTargets t;
  for (int l = 0; l < kNumModelLandmarks; ++l)
    t.position[l] = want.landmarks[l], t.valid[l] = true;
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 0.98}, 0));
  double iterations = 0, n = 0;
  for (auto _ : state) {
    PostureParams q = RestPosture({0, 0, 0.98}, 0.4);
    for (int p = kDofSpine; p < kNumDof; ++p) q[p] = 0.8 * truth[p];
    iterations += FitPosture(d, pairs, t, LandmarkFitOptions(), &q).iterations;
    ++n;
  }
  state.counters["pairs"] = static_cast<double>(pairs.size());
  state.counters["lm_iterations"] = iterations / n;
}

BENCHMARK(BM_PostureUpdate)->Arg(20)->Arg(25)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PostureUpdateSurface)->Arg(25)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PostureUpdateSurfaceRule)->Arg(25)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PostureUpdateSurfaceWrist)->Arg(25)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PostureStepWithGraph)->Arg(25)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PostureInitialise)->Arg(25)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fit)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mkpose

BENCHMARK_MAIN();
