// Multi-view voting (sec. 2.1) and the refined graph (sec. 2.2) on one frame set
// of four 640x480 Kinect views with a ~3000-point blob: the budget is
// flow + voting + refinement <= 20 ms on one core with DIS.
// Run pinned to one core: taskset -c 1 build-mvs/bench/mkpose_mvs_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "mkpose/geodesic/graph.h"
#include "mkpose/geometry/body.h"
#include "mkpose/mvs/mvs.h"
#include "mkpose/util/timer.h"
#include "texture.h"

namespace mkpose {
namespace {

constexpr int kW = 640, kH = 480;

// A T-pose of 15 capsules around (x0, 0), standing on the floor.
std::vector<Capsule> Body(double x0) {
  const Eigen::Vector3d o(x0, 0, 0);
  auto P = [&](double x, double y, double z) -> Eigen::Vector3d {
    return o + Eigen::Vector3d(x, y, z);
  };
  return {Capsule(P(0, 0, 1.55), P(0, 0, 1.70), 0.10, kHead),
          Capsule(P(0, 0, 1.15), P(0, 0, 1.40), 0.15, kTorso),
          Capsule(P(0, 0, 0.95), P(0, 0, 1.05), 0.15, kPelvis),
          Capsule(P(0.20, 0, 1.40), P(0.48, 0, 1.40), 0.05, kLUpperArm),
          Capsule(P(0.50, 0, 1.40), P(0.75, 0, 1.40), 0.04, kLForearm),
          Capsule(P(0.78, 0, 1.40), P(0.88, 0, 1.40), 0.04, kLHand),
          Capsule(P(-0.20, 0, 1.40), P(-0.48, 0, 1.40), 0.05, kRUpperArm),
          Capsule(P(-0.50, 0, 1.40), P(-0.75, 0, 1.40), 0.04, kRForearm),
          Capsule(P(-0.78, 0, 1.40), P(-0.88, 0, 1.40), 0.04, kRHand),
          Capsule(P(0.10, 0, 0.55), P(0.10, 0, 0.85), 0.07, kLThigh),
          Capsule(P(0.10, 0, 0.12), P(0.10, 0, 0.45), 0.05, kLShank),
          Capsule(P(0.10, 0.05, 0.04), P(0.10, 0.15, 0.04), 0.04, kLFoot),
          Capsule(P(-0.10, 0, 0.55), P(-0.10, 0, 0.85), 0.07, kRThigh),
          Capsule(P(-0.10, 0, 0.12), P(-0.10, 0, 0.45), 0.05, kRShank),
          Capsule(P(-0.10, 0.05, 0.04), P(-0.10, 0.15, 0.04), 0.04, kRFoot)};
}

// Points around the capsules' side surfaces, `spacing` apart.
std::vector<Eigen::Vector3f> Surface(const std::vector<Capsule>& body, double spacing) {
  std::vector<Eigen::Vector3f> pts;
  for (const Capsule& c : body) {
    const Eigen::Vector3d axis = (c.b - c.a).normalized();
    Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
    const double len = (c.b - c.a).norm();
    const int nl = std::max(1, static_cast<int>(len / spacing));
    const int nr = std::max(6, static_cast<int>(2 * M_PI * c.radius / spacing));
    for (int i = 0; i <= nl; ++i)
      for (int j = 0; j < nr; ++j) {
        const double a = 2 * M_PI * j / nr;
        // Radii 0.85..1.12 of the capsule's: the body is not the shape model.
        const double r = c.radius * (0.85 + 0.03 * ((7 * i + 3 * j) % 10));
        pts.push_back(
            (c.a + (c.b - c.a) * i / nl + r * (std::cos(a) * u + std::sin(a) * w))
                .cast<float>());
      }
  }
  return pts;
}

// Kinect-like camera at `eye` looking at (0, 0, 1).
VoteCamera Kinect(const Eigen::Vector3d& eye) {
  VoteCamera c;
  c.rgb.width = kW;
  c.rgb.height = kH;
  c.rgb.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
  c.rgb.dist << 0.05, -0.1, 0.001, -0.001, 0.0;
  const Eigen::Vector3d z = (Eigen::Vector3d(0, 0, 1) - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d(0, 0, 1)).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = y;
  R.row(2) = z;
  c.rgb_from_world.linear() = R;
  c.rgb_from_world.translation() = -R * eye;
  return c;
}

struct Scene {
  std::vector<Eigen::Vector3f> previous, current;
  std::vector<SubjectCapsules> posture;
  std::vector<VoteCamera> cameras;
  std::vector<ImageU8> frames;  // two frames per camera, alternated
  Graph naive;
  Scene() {
    SubjectCapsules s;
    s.capsules = Body(0);
    posture = {s};
    previous = Surface(Body(0), 0.021);
    current = Surface(Body(0.04), 0.021);  // moved 4 cm in 2-3 flow frames
    for (const Eigen::Vector3d& eye :
         {Eigen::Vector3d(3, 0, 1.8), Eigen::Vector3d(-3, 0.2, 1.8),
          Eigen::Vector3d(0.2, 3, 1.8), Eigen::Vector3d(0, -3, 1.8)})
      cameras.push_back(Kinect(eye));
    for (int k = 0; k < 4; ++k)
      for (int f = 0; f < 2; ++f)
        frames.push_back(test::TexturedFrame(kW, kH, 3.0 * f, 0, 11 + k));
    GraphOptions go;
    naive = BuildNaiveGraph(current, go);
  }
};
const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

FlowOptions FlowFor(int algorithm, bool half) {
  FlowOptions o;
  static const char* kAlgorithms[] = {"dis", "dis", "dis", "farneback", "dis", "dis"};
  static const char* kPresets[] = {"ultrafast", "fast", "medium", "ultrafast",
                                   "ultrafast", "ultrafast"};
  static const int kFinest[] = {-1, -1, -1, -1, 1, -1};
  o.algorithm = kAlgorithms[algorithm];
  o.dis_preset = kPresets[algorithm];
  o.dis_finest_scale = kFinest[algorithm];
  o.dis_prescale = algorithm != 5;  // 5: DIS's own pyramid from the full image
  o.half_resolution = half;
  return o;
}
const char* FlowName(int algorithm) {
  static const char* kNames[] = {"dis_ultrafast", "dis_fast", "dis_medium", "farneback",
                                 "dis_ultrafast_finest1", "dis_ultrafast_no_prescale"};
  return kNames[algorithm];
}

// One flow image of one 640x480 camera: args (algorithm, half resolution).
void BM_Flow(benchmark::State& state) {
  const Scene& scene = GetScene();
  FlowChain chain(FlowFor(state.range(0), state.range(1)));
  int64_t id = 0;
  chain.Push(id++, scene.frames[0]);
  for (auto _ : state) chain.Push(id, scene.frames[id % 2]), ++id;
  state.SetLabel(std::string(FlowName(state.range(0))) +
                 (state.range(1) ? " half" : " full"));
  state.counters["pixels"] = kW * kH;
}
BENCHMARK(BM_Flow)->ArgsProduct({{0, 1, 2, 3, 4, 5}, {0, 1}})->Unit(benchmark::kMillisecond);

// Four cameras' chains in turn (the frame set's flow part).
void BM_Flow4(benchmark::State& state) {
  const Scene& scene = GetScene();
  std::vector<FlowChain> chains;
  for (int k = 0; k < 4; ++k) chains.emplace_back(FlowOptions{});
  int64_t id = 0;
  for (int k = 0; k < 4; ++k) chains[k].Push(id, scene.frames[2 * k]);
  ++id;
  for (auto _ : state) {
    for (int k = 0; k < 4; ++k)
      chains[k].Push(id, scene.frames[2 * (state.range(0) ? k : 0) + id % 2]);
    if (state.range(1))
      for (auto& c : chains) c.DropBefore(id - 1);
    ++id;
  }
}
BENCHMARK(BM_Flow4)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_LabelPrevious(benchmark::State& state) {
  const Scene& scene = GetScene();
  LabelStats stats;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        LabelPreviousPoints(scene.previous, scene.posture, {}, &stats));
  state.counters["points"] = stats.points;
  state.counters["labelled_pct"] = 100.0 * stats.labelled / stats.points;
}
BENCHMARK(BM_LabelPrevious)->Unit(benchmark::kMillisecond);

// Chains of 2 flow frames, already computed: projection, moving, voting.
struct VoteSetup {
  std::vector<FlowChain> chains;
  std::vector<VoteCamera> cameras;
  std::vector<int> labels;
  explicit VoteSetup(const FlowOptions& flow) {
    const Scene& scene = GetScene();
    cameras = scene.cameras;
    for (int k = 0; k < 4; ++k) {
      chains.emplace_back(flow);
      for (int f = 0; f < 3; ++f) chains[k].Push(f, scene.frames[2 * k + f % 2]);
    }
    for (int k = 0; k < 4; ++k) cameras[k].flow = &chains[k];
    labels = LabelPreviousPoints(scene.previous, scene.posture, {});
  }
};

void ReportVote(benchmark::State& state, const VoteResult& r) {
  state.counters["points"] = r.stats.points;
  state.counters["previous_points"] = r.stats.previous_points;
  state.counters["unambiguous_pct"] = 100.0 * r.stats.unambiguous / r.stats.points;
  state.counters["tie_pct"] = 100.0 * r.stats.tie / r.stats.points;
  state.counters["fallback_pct"] = 100.0 * r.stats.fallback_3d / r.stats.points;
  state.counters["unlabelled_pct"] = 100.0 * r.stats.unlabelled / r.stats.points;
}

void BM_Vote(benchmark::State& state) {
  const Scene& scene = GetScene();
  VoteSetup setup(FlowOptions{});
  MultiViewVoter voter(VoteOptions{});
  VoteResult r;
  for (auto _ : state) {
    voter.SetPrevious(setup.cameras, 0, 2, scene.previous, setup.labels, {},
                      scene.posture);
    r = voter.Vote(scene.current, {});
  }
  ReportVote(state, r);
}
BENCHMARK(BM_Vote)->Unit(benchmark::kMillisecond);

// The grid's nearest-moved-point search against the brute force it replaces.
void BM_Nearest(benchmark::State& state) {
  const Scene& scene = GetScene();
  const VoteCamera& cam = scene.cameras[0];
  std::vector<Eigen::Vector2f> prev, cur;
  for (const auto& p : scene.previous)
    prev.push_back(cam.rgb.Project(cam.rgb_from_world * p.cast<double>()).cast<float>());
  for (const auto& p : scene.current)
    cur.push_back(cam.rgb.Project(cam.rgb_from_world * p.cast<double>()).cast<float>());
  const PixelGrid grid(prev, kW, kH, 8);
  const float radius = 19;
  for (auto _ : state) {
    int found = 0;
    if (state.range(0) == 0) {
      for (const auto& q : cur) found += grid.Nearest(q, radius) >= 0;
    } else {
      for (const auto& q : cur) {
        int best = -1;
        float best_d2 = radius * radius;
        for (size_t j = 0; j < prev.size(); ++j) {
          const float d2 = (prev[j] - q).squaredNorm();
          if (d2 < best_d2) best_d2 = d2, best = static_cast<int>(j);
        }
        found += best >= 0;
      }
    }
    benchmark::DoNotOptimize(found);
  }
  state.SetLabel(state.range(0) == 0 ? "grid" : "brute force");
  state.counters["queries"] = static_cast<double>(cur.size());
}
BENCHMARK(BM_Nearest)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_NaiveGraph(benchmark::State& state) {
  const Scene& scene = GetScene();
  Graph g;
  for (auto _ : state) g = BuildNaiveGraph(scene.current, GraphOptions{});
  state.counters["edges"] = static_cast<double>(g.num_edges());
}
BENCHMARK(BM_NaiveGraph)->Unit(benchmark::kMillisecond);

void BM_Refine(benchmark::State& state) {
  const Scene& scene = GetScene();
  VoteSetup setup(FlowOptions{});
  MultiViewVoter voter(VoteOptions{});
  voter.SetPrevious(setup.cameras, 0, 2, scene.previous, setup.labels, {}, scene.posture);
  const VoteResult r = voter.Vote(scene.current, {});
  RefineStats s;
  // Arg 1: the default (the contact band's vertices hung as leaves); 2: the
  // band with contact_edges = between; 0: sec. 2.2's rules alone.
  RefineOptions o;
  if (state.range(0) == 0) o.contact_fraction = 0;
  if (state.range(0) == 2) o.contact_edges = "between";
  for (auto _ : state)
    benchmark::DoNotOptimize(RefineGraph(scene.naive, r.labels, o, &s));
  state.counters["naive_edges"] = static_cast<double>(s.naive_edges);
  state.counters["refined_edges"] = static_cast<double>(s.refined_edges);
  state.counters["contact_vertices"] = static_cast<double>(s.contact_vertices);
}
BENCHMARK(BM_Refine)->Arg(1)->Arg(2)->Arg(0)->Unit(benchmark::kMillisecond);

// The budget: one frame set = one new flow image per camera (4 views),
// labelling the previous blob, voting over 2-frame chains (and keeping the
// hands apart, mvs.hands), refining the graph.
void BM_FrameSet(benchmark::State& state) {
  const Scene& scene = GetScene();
  const FlowOptions flow = FlowFor(state.range(0), state.range(1));
  std::vector<FlowChain> chains;
  for (int k = 0; k < 4; ++k) chains.emplace_back(flow);
  std::vector<VoteCamera> cameras = scene.cameras;
  for (int k = 0; k < 4; ++k) cameras[k].flow = &chains[k];
  int64_t id = 0;
  for (; id < 2; ++id)
    for (int k = 0; k < 4; ++k) chains[k].Push(id, scene.frames[2 * k + id % 2]);
  MultiViewVoter voter(VoteOptions{});
  VoteResult r;
  RefineStats s;
  HandHistory hands;  // mvs.hands, counted with the vote
  double flow_ms = 0, label_ms = 0, vote_ms = 0, refine_ms = 0;
  for (auto _ : state) {
    Stopwatch w;
    for (int k = 0; k < 4; ++k) chains[k].Push(id, scene.frames[2 * k + id % 2]);
    flow_ms += w.ElapsedMs();
    w.Restart();
    const std::vector<int> labels =
        LabelPreviousPoints(scene.previous, scene.posture, {});
    label_ms += w.ElapsedMs();
    w.Restart();
    voter.SetPrevious(cameras, id - 2, id, scene.previous, labels, {}, scene.posture);
    r = voter.Vote(scene.current, {});
    SeparateHands(scene.current, hands, id, HandOptions{}, &r.labels);
    RecordHands(scene.current, r.labels, id, HandOptions{}, &hands);
    vote_ms += w.ElapsedMs();
    w.Restart();
    benchmark::DoNotOptimize(RefineGraph(scene.naive, r.labels, {}, &s));
    refine_ms += w.ElapsedMs();
    for (auto& c : chains) c.DropBefore(id - 1);
    ++id;
  }
  // Wall-clock ms per frame set of each stage.
  const double n = static_cast<double>(state.iterations());
  state.counters["flow_ms"] = flow_ms / n;
  state.counters["label_ms"] = label_ms / n;
  state.counters["vote_ms"] = vote_ms / n;
  state.counters["refine_ms"] = refine_ms / n;
  state.SetLabel(std::string(FlowName(state.range(0))) +
                 (state.range(1) ? " half" : " full"));
  ReportVote(state, r);
  state.counters["views"] = 4;
  state.counters["fewer_edges_pct"] =
      100.0 * (s.naive_edges - s.refined_edges) / s.naive_edges;
}
BENCHMARK(BM_FrameSet)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mkpose

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the budget says
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
