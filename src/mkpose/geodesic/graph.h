// The geodesic distance graph (GDG, sec. 1 and 2): a vertex per blob point,
// edges between neighbours, each weighted by the Euclidean distance.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace mkpose {

// Adjacency in compressed rows: the neighbours of vertex v are
// targets[offsets[v] .. offsets[v+1]), with weights (metres) alongside.
// Edges are directed entries; the naive graph stores each edge both ways, and
// every graph mkpose builds is symmetric when handed to shortest paths.
struct Graph {
  int num_vertices = 0;
  std::vector<int> offsets{0};
  std::vector<int> targets;
  std::vector<float> weights;

  int64_t num_directed_edges() const { return static_cast<int64_t>(targets.size()); }
  // Undirected edges of a symmetric graph.
  int64_t num_edges() const { return num_directed_edges() / 2; }
  int degree(int v) const { return offsets[v + 1] - offsets[v]; }
};

struct GraphOptions {
  // sec. 2: "we use a 3D search radius in metres instead of a 2D search radius
  // in pixels". The paper gives no value; 1.5 voxel leaves of the default 3 cm
  // grid link each point to its 26-neighbourhood-ish ring.
  double search_radius_m = 0.05;
  // Cap on neighbours per vertex (0 = none); keeps dense clouds' graphs bounded.
  int max_neighbours = 0;
  bool Check(std::string* why) const;
};

// All neighbour pairs within a radius, found on a uniform hash grid with cells
// of the radius' size. Neighbour lists are sorted by index: the result depends
// only on the points' order and values.
class RadiusNeighbours {
 public:
  RadiusNeighbours(const std::vector<Eigen::Vector3f>& points, double radius_m);
  // Appends to `out` the indices j != i with |p_j - p_i| <= radius, sorted.
  void Find(int i, std::vector<int>* out) const;
  // Every vertex's Find() at once as compressed rows (graph.h's Graph layout),
  // each weight the Euclidean distance: what BuildNaiveGraph stores, bit for
  // bit, without a sort per row.
  void FindAll(std::vector<int>* offsets, std::vector<int>* targets,
               std::vector<float>* weights) const;

 private:
  const std::vector<Eigen::Vector3f>& points_;
  float radius_;
  Eigen::Vector3f origin_;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<int> cell_start_;  // cell -> first index in sorted_
  std::vector<int> sorted_;      // point indices grouped by cell
  std::vector<Eigen::Vector3f> sorted_points_;  // their points, in the same order
  int Cell(const Eigen::Vector3f& p, int* cx, int* cy, int* cz) const;
};

// sec. 1: "edges are created between each vertex and all neighbours located
// within a maximum search radius", weight = Euclidean distance.
Graph BuildNaiveGraph(const std::vector<Eigen::Vector3f>& points,
                      const GraphOptions& options);

// Makes a graph symmetric: the union of each directed entry and its reverse
// (duplicates removed, rows sorted).
Graph Symmetrize(const Graph& graph);

}  // namespace mkpose
