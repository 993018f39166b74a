#include "mkpose/geodesic/graph.h"

#include <algorithm>
#include <cmath>

#include "mkpose/util/check.h"

namespace mkpose {

bool GraphOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GT(search_radius_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(max_neighbours, 0);
  return true;
}

RadiusNeighbours::RadiusNeighbours(const std::vector<Eigen::Vector3f>& points,
                                   double radius_m)
    : points_(points), radius_(static_cast<float>(radius_m)) {
  if (points.empty()) {
    origin_.setZero();
    cell_start_.assign(2, 0);
    return;
  }
  Eigen::Vector3f lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_ = lo;
  const Eigen::Vector3f extent = (hi - lo) / radius_;
  nx_ = static_cast<int>(extent.x()) + 1;
  ny_ = static_cast<int>(extent.y()) + 1;
  nz_ = static_cast<int>(extent.z()) + 1;
  const size_t num_cells = static_cast<size_t>(nx_) * ny_ * nz_;
  std::vector<int> cell_of(points.size());
  cell_start_.assign(num_cells + 1, 0);
  int cx, cy, cz;
  for (size_t i = 0; i < points.size(); ++i) {
    cell_of[i] = Cell(points[i], &cx, &cy, &cz);
    ++cell_start_[cell_of[i] + 1];
  }
  for (size_t c = 0; c < num_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(points.size());
  sorted_points_.resize(points.size());
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < points.size(); ++i) {
    const int k = fill[cell_of[i]]++;
    sorted_[k] = static_cast<int>(i);
    sorted_points_[k] = points[i];
  }
}

int RadiusNeighbours::Cell(const Eigen::Vector3f& p, int* cx, int* cy, int* cz) const {
  const Eigen::Vector3f c = (p - origin_) / radius_;
  *cx = std::clamp(static_cast<int>(c.x()), 0, nx_ - 1);
  *cy = std::clamp(static_cast<int>(c.y()), 0, ny_ - 1);
  *cz = std::clamp(static_cast<int>(c.z()), 0, nz_ - 1);
  return (*cz * ny_ + *cy) * nx_ + *cx;
}

void RadiusNeighbours::Find(int i, std::vector<int>* out) const {
  const Eigen::Vector3f p = points_[i];
  const float r2 = radius_ * radius_;
  int cx, cy, cz;
  Cell(p, &cx, &cy, &cz);
  const size_t first = out->size();
  const int x0 = std::max(0, cx - 1), x1 = std::min(nx_ - 1, cx + 1);
  // The x-neighbours of a cell are consecutive cells, so each (z, y) row of
  // the 3x3x3 block is one run of sorted_ (points stored alongside, in order).
  for (int z = std::max(0, cz - 1); z <= std::min(nz_ - 1, cz + 1); ++z)
    for (int y = std::max(0, cy - 1); y <= std::min(ny_ - 1, cy + 1); ++y) {
      const int row = (z * ny_ + y) * nx_;
      const int end = cell_start_[row + x1 + 1];
      for (int k = cell_start_[row + x0]; k < end; ++k) {
        if ((sorted_points_[k] - p).squaredNorm() > r2) continue;
        const int j = sorted_[k];
        if (j != i) out->push_back(j);
      }
    }
  std::sort(out->begin() + first, out->end());
}

void RadiusNeighbours::FindAll(std::vector<int>* offsets, std::vector<int>* targets,
                               std::vector<float>* weights) const {
  const int n = static_cast<int>(points_.size());
  offsets->assign(n + 1, 0);
  targets->clear();
  weights->clear();
  if (n == 0) return;
  const float r2 = radius_ * radius_;
  // Pass 1: each vertex's neighbours in the order the cells hold them (rows
  // unsorted), found branch-free: every candidate is written and the end moves
  // on only for a neighbour. The squared distance is the one Find() tests and
  // its root the weight BuildNaiveGraph stores: sqrt of the same float is norm().
  // The transpose has the same offsets (symmetric relation): rows are counted
  // straight into *offsets.
  std::vector<int>& row_offsets = *offsets;
  std::vector<int> row_targets;
  std::vector<float> row_weights;
  row_targets.reserve(static_cast<size_t>(n) * 20);
  row_weights.reserve(static_cast<size_t>(n) * 20);
  std::vector<int> cand;
  std::vector<float> cand_d2;
  int cx, cy, cz;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f p = points_[i];
    Cell(p, &cx, &cy, &cz);
    const int x0 = std::max(0, cx - 1), x1 = std::min(nx_ - 1, cx + 1);
    size_t m = 0;
    for (int z = std::max(0, cz - 1); z <= std::min(nz_ - 1, cz + 1); ++z)
      for (int y = std::max(0, cy - 1); y <= std::min(ny_ - 1, cy + 1); ++y) {
        const int row = (z * ny_ + y) * nx_;
        const int begin = cell_start_[row + x0], end = cell_start_[row + x1 + 1];
        if (cand.size() < m + (end - begin)) {
          cand.resize(2 * (m + (end - begin)));
          cand_d2.resize(cand.size());
        }
        for (int k = begin; k < end; ++k) {
          const float d2 = (sorted_points_[k] - p).squaredNorm();
          const int j = sorted_[k];
          cand[m] = j;
          cand_d2[m] = d2;
          m += (d2 <= r2) & (j != i);
        }
      }
    for (size_t a = 0; a < m; ++a) {
      row_targets.push_back(cand[a]);
      row_weights.push_back(std::sqrt(cand_d2[a]));
    }
    row_offsets[i + 1] = static_cast<int>(row_targets.size());
  }
  // Pass 2: the transpose, filled by rows in ascending order, has every row
  // sorted by target; the relation is symmetric (|p_j - p_i| is bit-identical
  // to |p_i - p_j| in IEEE arithmetic), so the transpose is the graph itself,
  // with the same offsets and each weight computed from its reversed pair.
  targets->resize(row_targets.size());
  weights->resize(row_targets.size());
  std::vector<int> fill(row_offsets.begin(), row_offsets.end() - 1);
  for (int v = 0; v < n; ++v)
    for (int k = row_offsets[v]; k < row_offsets[v + 1]; ++k) {
      const int at = fill[row_targets[k]]++;
      (*targets)[at] = v;
      (*weights)[at] = row_weights[k];
    }
}

Graph BuildNaiveGraph(const std::vector<Eigen::Vector3f>& points,
                      const GraphOptions& options) {
  Graph g;
  g.num_vertices = static_cast<int>(points.size());
  RadiusNeighbours neighbours(points, options.search_radius_m);
  if (options.max_neighbours == 0) {
    neighbours.FindAll(&g.offsets, &g.targets, &g.weights);
    return g;
  }
  g.offsets.assign(points.size() + 1, 0);
  g.targets.reserve(points.size() * 16);
  g.weights.reserve(points.size() * 16);
  std::vector<int> found;
  std::vector<std::pair<float, int>> by_distance;
  for (int i = 0; i < g.num_vertices; ++i) {
    found.clear();
    neighbours.Find(i, &found);
    if (static_cast<int>(found.size()) > options.max_neighbours) {
      by_distance.clear();
      for (int j : found) by_distance.emplace_back((points[j] - points[i]).norm(), j);
      std::sort(by_distance.begin(), by_distance.end());
      found.clear();
      for (int k = 0; k < options.max_neighbours; ++k)
        found.push_back(by_distance[k].second);
      std::sort(found.begin(), found.end());
    }
    for (int j : found) {
      g.targets.push_back(j);
      g.weights.push_back((points[j] - points[i]).norm());
    }
    g.offsets[i + 1] = static_cast<int>(g.targets.size());
  }
  // With a neighbour cap the relation is no longer symmetric.
  return Symmetrize(g);
}

Graph Symmetrize(const Graph& graph) {
  std::vector<std::vector<std::pair<int, float>>> rows(graph.num_vertices);
  for (int v = 0; v < graph.num_vertices; ++v)
    for (int k = graph.offsets[v]; k < graph.offsets[v + 1]; ++k) {
      rows[v].emplace_back(graph.targets[k], graph.weights[k]);
      rows[graph.targets[k]].emplace_back(v, graph.weights[k]);
    }
  Graph out;
  out.num_vertices = graph.num_vertices;
  out.offsets.assign(graph.num_vertices + 1, 0);
  for (int v = 0; v < graph.num_vertices; ++v) {
    auto& row = rows[v];
    std::sort(row.begin(), row.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    int last = -1;
    for (const auto& [t, w] : row) {
      if (t == last) continue;
      last = t;
      out.targets.push_back(t);
      out.weights.push_back(w);
    }
    out.offsets[v + 1] = static_cast<int>(out.targets.size());
  }
  return out;
}

}  // namespace mkpose
