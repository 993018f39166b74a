#include "mkpose/geodesic/dijkstra.h"

#include <gtest/gtest.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>
#include <cstring>
#include <functional>
#include <queue>
#include <random>

#include "mkpose/geodesic/graph.h"
#include "test_body.h"

namespace mkpose {
namespace {

std::vector<Eigen::Vector3f> RandomCloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 0.5f);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& v : p) v = {u(rng), u(rng), u(rng) * 0.2f};
  return p;
}

// Reference: Bellman-Ford relaxation to a fixed point (slow, obviously right).
std::vector<float> BellmanFord(const Graph& g, const std::vector<int>& sources) {
  std::vector<float> d(g.num_vertices, kUnreachable);
  for (int s : sources) d[s] = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int v = 0; v < g.num_vertices; ++v)
      for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k)
        if (d[v] + g.weights[k] < d[g.targets[k]]) {
          d[g.targets[k]] = d[v] + g.weights[k];
          changed = true;
        }
  }
  return d;
}


// The binary-heap version Dijkstra() replaced (std::priority_queue of
// (distance, vertex) pairs, lazy deletion), kept as the bit-exact reference:
// the 4-ary key heap must pop the same entries in the same order.
void PairHeapRun(const Graph& g,
                 std::priority_queue<std::pair<float, int>, std::vector<std::pair<float, int>>,
                                     std::greater<std::pair<float, int>>>* heap,
                 std::vector<float>* distance, std::vector<int>* predecessor,
                 float max_distance) {
  std::vector<float>& d = *distance;
  while (!heap->empty()) {
    const auto [dv, v] = heap->top();
    heap->pop();
    if (dv > max_distance) break;
    if (dv > d[v]) continue;
    for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
      const int t = g.targets[k];
      const float nd = dv + g.weights[k];
      if (nd < d[t]) {
        d[t] = nd;
        (*predecessor)[t] = v;
        heap->push({nd, t});
      }
    }
  }
}

void PairHeapDijkstra(const Graph& g, const std::vector<int>& sources,
                      std::vector<float>* d, std::vector<int>* pred,
                      float max_distance = kUnreachable) {
  d->assign(g.num_vertices, kUnreachable);
  pred->assign(g.num_vertices, -1);
  std::priority_queue<std::pair<float, int>, std::vector<std::pair<float, int>>,
                      std::greater<std::pair<float, int>>>
      heap;
  for (int s : sources) {
    (*d)[s] = 0.f;
    heap.push({0.f, s});
  }
  PairHeapRun(g, &heap, d, pred, max_distance);
}

void PairHeapAddSource(const Graph& g, int source, std::vector<float>* d,
                       std::vector<int>* pred) {
  (*d)[source] = 0.f;
  (*pred)[source] = -1;
  std::priority_queue<std::pair<float, int>, std::vector<std::pair<float, int>>,
                      std::greater<std::pair<float, int>>>
      heap;
  heap.push({0.f, source});
  PairHeapRun(g, &heap, d, pred, kUnreachable);
}

void ExpectSameBits(const std::vector<float>& a, const std::vector<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
}

// A graph full of distance ties: a lattice with unit-ish weights in few
// distinct values (many equal-length paths), plus zero-weight edges.
Graph TieLattice(int n) {
  Graph g;
  g.num_vertices = n * n;
  g.offsets.assign(g.num_vertices + 1, 0);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int v = y * n + x;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= n || yy >= n) continue;
          g.targets.push_back(yy * n + xx);
          // Zero weights along one diagonal strip, 0.25 / 0.5 elsewhere.
          g.weights.push_back((x + y) % 7 == 0 && (xx + yy) % 7 == 0 ? 0.f
                              : dx != 0 && dy != 0                    ? 0.5f
                                                                      : 0.25f);
        }
      g.offsets[v + 1] = static_cast<int>(g.targets.size());
    }
  return g;
}

TEST(Dijkstra, BitIdenticalToThePairHeapVersionTiesAndAll) {
  const auto body = test::MakeTestBody(test::TPose(1.7, 0.3));
  std::vector<std::pair<Graph, std::vector<int>>> cases;
  cases.push_back({BuildNaiveGraph(body.points, GraphOptions()), {17}});
  cases.push_back({BuildNaiveGraph(body.points, GraphOptions()), {3, 900, 1500, 4}});
  cases.push_back({BuildNaiveGraph(RandomCloud(800, 9), GraphOptions()), {0, 1, 2}});
  cases.push_back({TieLattice(40), {0}});
  cases.push_back({TieLattice(31), {500, 7, 7, 960}});
  for (const auto& [g, sources] : cases) {
    for (float max_distance : {kUnreachable, 0.4f, 3.f}) {
      std::vector<float> d, ref_d;
      std::vector<int> pred, ref_pred;
      Dijkstra(g, sources, &d, &pred, max_distance);
      PairHeapDijkstra(g, sources, &ref_d, &ref_pred, max_distance);
      ExpectSameBits(d, ref_d);
      EXPECT_EQ(pred, ref_pred);
    }
    // AGEX's incremental sources.
    std::vector<float> d, ref_d;
    std::vector<int> pred, ref_pred;
    Dijkstra(g, {sources[0]}, &d, &pred);
    PairHeapDijkstra(g, {sources[0]}, &ref_d, &ref_pred);
    for (int s : {g.num_vertices / 2, g.num_vertices - 1, 5}) {
      DijkstraAddSource(g, s, &d, &pred);
      PairHeapAddSource(g, s, &ref_d, &ref_pred);
      ExpectSameBits(d, ref_d);
      EXPECT_EQ(pred, ref_pred);
    }
  }
}

TEST(Dijkstra, MatchesBellmanFordMultiSource) {
  const auto pts = RandomCloud(600, 3);
  GraphOptions go;
  go.search_radius_m = 0.06;
  const Graph g = BuildNaiveGraph(pts, go);
  std::vector<float> d;
  std::vector<int> pred;
  Dijkstra(g, {5, 100, 321}, &d, &pred);
  const auto ref = BellmanFord(g, {5, 100, 321});
  for (int v = 0; v < g.num_vertices; ++v) {
    if (ref[v] == kUnreachable) {
      EXPECT_EQ(d[v], kUnreachable);
      continue;
    }
    EXPECT_NEAR(d[v], ref[v], 1e-5) << v;
    // The predecessor chain realises the distance.
    const auto path = PathTo(pred, d, v);
    ASSERT_FALSE(path.empty());
    float len = 0;
    for (size_t i = 1; i < path.size(); ++i)
      len += (pts[path[i]] - pts[path[i - 1]]).norm();
    EXPECT_NEAR(len, d[v], 1e-4);
  }
}

// The library reference: Boost.Graph's Dijkstra on a body blob's naive graph.
TEST(Dijkstra, MatchesBoostGraphOnABodyBlob) {
  const auto body = test::MakeTestBody(test::TPose(1.7, 0.3));
  const Graph g = BuildNaiveGraph(body.points, GraphOptions());
  using G = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS,
                                  boost::no_property,
                                  boost::property<boost::edge_weight_t, float>>;
  G bg(g.num_vertices);
  for (int v = 0; v < g.num_vertices; ++v)
    for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k)
      boost::add_edge(v, g.targets[k], g.weights[k], bg);
  std::vector<float> ref(g.num_vertices);
  boost::dijkstra_shortest_paths(bg, 17, boost::distance_map(ref.data()));
  std::vector<float> d;
  Dijkstra(g, {17}, &d);
  for (int v = 0; v < g.num_vertices; ++v) {
    if (ref[v] == std::numeric_limits<float>::max()) {
      EXPECT_EQ(d[v], kUnreachable);
    } else {
      EXPECT_NEAR(d[v], ref[v], 1e-5) << v;
    }
  }
}

TEST(Dijkstra, AddSourceEqualsFullRun) {
  const auto pts = RandomCloud(500, 4);
  const Graph g = BuildNaiveGraph(pts, GraphOptions());
  std::vector<float> inc, full;
  Dijkstra(g, {0}, &inc);
  DijkstraAddSource(g, 77, &inc);
  DijkstraAddSource(g, 200, &inc);
  Dijkstra(g, {0, 77, 200}, &full);
  for (int v = 0; v < g.num_vertices; ++v) {
    if (full[v] == kUnreachable)
      EXPECT_EQ(inc[v], kUnreachable);
    else
      EXPECT_NEAR(inc[v], full[v], 1e-5);
  }
}

TEST(Dijkstra, UnreachableIsInfinityAndComponentsCounted) {
  // Two points far apart plus a pair: three vertices in 2 components, one alone.
  std::vector<Eigen::Vector3f> pts = {{0, 0, 0}, {0.02f, 0, 0}, {1, 1, 1}};
  const Graph g = BuildNaiveGraph(pts, GraphOptions());
  std::vector<float> d;
  std::vector<int> pred;
  Dijkstra(g, {0}, &d, &pred);
  EXPECT_FLOAT_EQ(d[1], 0.02f);
  EXPECT_EQ(d[2], kUnreachable);
  EXPECT_EQ(pred[2], -1);
  EXPECT_TRUE(PathTo(pred, d, 2).empty());
  std::vector<int> comp;
  EXPECT_EQ(ConnectedComponents(g, &comp), 2);
  EXPECT_EQ(comp[0], comp[1]);
  EXPECT_NE(comp[0], comp[2]);
}

TEST(Dijkstra, TiesBrokenDeterministically) {
  // A square: vertex 3 is reached at equal length through 1 and through 2;
  // the lower-index vertex settles first and keeps it.
  std::vector<Eigen::Vector3f> pts = {
      {0, 0, 0}, {0.03f, 0, 0}, {0, 0.03f, 0}, {0.03f, 0.03f, 0}};
  GraphOptions go;
  go.search_radius_m = 0.035;
  const Graph g = BuildNaiveGraph(pts, go);
  std::vector<float> d;
  std::vector<int> pred;
  Dijkstra(g, {0}, &d, &pred);
  EXPECT_EQ(pred[3], 1);
}

}  // namespace
}  // namespace mkpose
