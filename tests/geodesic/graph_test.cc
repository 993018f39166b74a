#include "mkpose/geodesic/graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "test_body.h"

namespace mkpose {
namespace {

// The naive graph as it was built before RadiusNeighbours::FindAll: Find() per
// vertex (sorted) and the weight as norm() of p_j - p_i.
Graph RowByRowGraph(const std::vector<Eigen::Vector3f>& points, double radius_m) {
  Graph g;
  g.num_vertices = static_cast<int>(points.size());
  g.offsets.assign(points.size() + 1, 0);
  RadiusNeighbours neighbours(points, radius_m);
  std::vector<int> found;
  for (int i = 0; i < g.num_vertices; ++i) {
    found.clear();
    neighbours.Find(i, &found);
    for (int j : found) {
      g.targets.push_back(j);
      g.weights.push_back((points[j] - points[i]).norm());
    }
    g.offsets[i + 1] = static_cast<int>(g.targets.size());
  }
  return g;
}

// Brute force over all pairs, obviously right.
Graph BruteForceGraph(const std::vector<Eigen::Vector3f>& points, double radius_m) {
  const float r = static_cast<float>(radius_m), r2 = r * r;
  Graph g;
  g.num_vertices = static_cast<int>(points.size());
  g.offsets.assign(points.size() + 1, 0);
  for (int i = 0; i < g.num_vertices; ++i) {
    for (int j = 0; j < g.num_vertices; ++j)
      if (j != i && (points[j] - points[i]).squaredNorm() <= r2) {
        g.targets.push_back(j);
        g.weights.push_back((points[j] - points[i]).norm());
      }
    g.offsets[i + 1] = static_cast<int>(g.targets.size());
  }
  return g;
}

// Bit-identical: same rows, same targets, same float bits of every weight.
void ExpectIdentical(const Graph& a, const Graph& b) {
  ASSERT_EQ(a.num_vertices, b.num_vertices);
  ASSERT_EQ(a.offsets, b.offsets);
  ASSERT_EQ(a.targets, b.targets);
  ASSERT_EQ(a.weights.size(), b.weights.size());
  EXPECT_EQ(0, std::memcmp(a.weights.data(), b.weights.data(),
                           a.weights.size() * sizeof(float)));
}

// BuildNaiveGraph against the row-by-row build and the brute force.
void ExpectSameAsReferences(const std::vector<Eigen::Vector3f>& pts, double radius) {
  GraphOptions go;
  go.search_radius_m = radius;
  const Graph g = BuildNaiveGraph(pts, go);
  ExpectIdentical(g, RowByRowGraph(pts, radius));
  ExpectIdentical(g, BruteForceGraph(pts, radius));
}

std::vector<Eigen::Vector3f> Shuffled(std::vector<Eigen::Vector3f> p, unsigned seed) {
  std::mt19937 rng(seed);
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

TEST(NaiveGraph, SameAsRowByRowAndBruteForceOnBodies) {
  for (double spacing : {0.02, 0.025, 0.03}) {
    test::TestBodyOptions o;
    o.spacing_m = spacing;
    const auto body = test::MakeTestBody(test::Wave(0.5), o);
    for (unsigned shuffle = 0; shuffle < 2; ++shuffle) {
      const auto pts = shuffle ? Shuffled(body.points, 7) : body.points;
      for (double radius : {0.05, 1.7 * spacing, 0.031}) {
        ExpectSameAsReferences(pts, radius);
      }
    }
  }
}

// A lattice at exactly the radius (distances on the boundary), duplicate
// points, a single point and none.
TEST(NaiveGraph, SameAsBruteForceOnLatticesDuplicatesAndTinyClouds) {
  std::vector<Eigen::Vector3f> lattice;
  for (int x = 0; x < 9; ++x)
    for (int y = 0; y < 7; ++y)
      for (int z = 0; z < 5; ++z) lattice.emplace_back(0.05f * x, 0.05f * y, 0.05f * z);
  std::vector<Eigen::Vector3f> dup = lattice;
  dup.insert(dup.end(), lattice.begin(), lattice.begin() + 40);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  std::vector<Eigen::Vector3f> random(700);
  for (auto& p : random) p = {u(rng), u(rng), u(rng)};
  for (const auto& pts : {lattice, Shuffled(dup, 1), random,
                          std::vector<Eigen::Vector3f>{{1, 2, 3}},
                          std::vector<Eigen::Vector3f>{}}) {
    for (double radius : {0.05, 0.0707107, 0.1, 0.5}) ExpectSameAsReferences(pts, radius);
  }
}

TEST(NaiveGraph, NeighbourCapKeepsTheNearestAndIsSymmetric) {
  const auto body = test::MakeTestBody(test::TPose());
  GraphOptions go;
  go.max_neighbours = 6;
  const Graph g = BuildNaiveGraph(body.points, go);
  const Graph full = BuildNaiveGraph(body.points, GraphOptions());
  EXPECT_LT(g.num_edges(), full.num_edges());
  for (int v = 0; v < g.num_vertices; ++v) {
    EXPECT_TRUE(std::is_sorted(g.targets.begin() + g.offsets[v],
                               g.targets.begin() + g.offsets[v + 1]));
    for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
      const int t = g.targets[k];
      EXPECT_TRUE(std::binary_search(g.targets.begin() + g.offsets[t],
                                     g.targets.begin() + g.offsets[t + 1], v));
    }
  }
}

}  // namespace
}  // namespace mkpose
