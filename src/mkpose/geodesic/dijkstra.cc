#include "mkpose/geodesic/dijkstra.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>

namespace mkpose {

namespace {
// The heap holds (distance, vertex) entries as one 64-bit key: the distance's
// float bits above the vertex. For distances >= +0 (all of them: weights are
// >= 0, and -0 is made +0) the integer order of the bits is the float order,
// so the key order is the (distance, vertex) order of std::pair: the same
// minimum is popped at every step as with std::priority_queue<pair<float,
// int>>, and each pushed key is unique (a vertex is pushed again only with a
// strictly smaller distance), so the run is the same, ties and all.
uint64_t Key(float d, int v) {
  uint32_t bits;
  const float canonical = d + 0.f;  // -0 -> +0
  std::memcpy(&bits, &canonical, sizeof bits);
  return (static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(v);
}
float KeyDistance(uint64_t key) {
  const uint32_t bits = static_cast<uint32_t>(key >> 32);
  float d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}
int KeyVertex(uint64_t key) { return static_cast<int>(static_cast<uint32_t>(key)); }

// A 4-ary min-heap of keys, indexed by vertex: a vertex is in it at most
// once, and a shorter distance found for a queued vertex lowers its key in
// place (no stale entries to pop). The live entries of a lazy-deletion heap
// are popped in key order too, and its stale ones are skipped (they only ever
// lie above their vertex's live key), so the vertices are settled in the same
// order: the same relaxations, the same results.
class VertexHeap {
 public:
  explicit VertexHeap(int num_vertices) : pos_(num_vertices, -1) {}
  bool empty() const { return h_.empty(); }
  uint64_t top() const { return h_[0]; }
  // Queues v with `key`, or lowers its key (keys of a vertex only decrease).
  void push(uint64_t key) {
    const int v = KeyVertex(key);
    int i = pos_[v];
    if (i < 0) {
      i = static_cast<int>(h_.size());
      h_.push_back(key);
    }
    while (i > 0) {
      const int parent = (i - 1) / 4;
      if (h_[parent] <= key) break;
      h_[i] = h_[parent];
      pos_[KeyVertex(h_[i])] = i;
      i = parent;
    }
    h_[i] = key;
    pos_[v] = i;
  }
  void pop() {
    pos_[KeyVertex(h_[0])] = -1;
    const uint64_t key = h_.back();
    h_.pop_back();
    const int n = static_cast<int>(h_.size());
    if (n == 0) return;
    int i = 0;
    while (true) {
      const int first = 4 * i + 1;
      if (first >= n) break;
      int best = first;
      const int last = std::min(first + 4, n);
      for (int c = first + 1; c < last; ++c)
        if (h_[c] < h_[best]) best = c;
      if (h_[best] >= key) break;
      h_[i] = h_[best];
      pos_[KeyVertex(h_[i])] = i;
      i = best;
    }
    h_[i] = key;
    pos_[KeyVertex(key)] = i;
  }

 private:
  std::vector<uint64_t> h_;
  std::vector<int> pos_;  // vertex -> index in h_, -1 when not queued
};

void Run(const Graph& g, VertexHeap* heap, std::vector<float>* distance,
         std::vector<int>* predecessor, float max_distance = kUnreachable) {
  std::vector<float>& d = *distance;
  while (!heap->empty()) {
    const uint64_t key = heap->top();
    heap->pop();
    const float dv = KeyDistance(key);
    const int v = KeyVertex(key);
    if (dv > max_distance) break;
    for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
      const int t = g.targets[k];
      const float nd = dv + g.weights[k];
      if (nd < d[t]) {
        d[t] = nd;
        if (predecessor) (*predecessor)[t] = v;
        heap->push(Key(nd, t));
      }
    }
  }
}
}  // namespace

void Dijkstra(const Graph& graph, const std::vector<int>& sources,
              std::vector<float>* distance, std::vector<int>* predecessor,
              float max_distance_m) {
  distance->assign(graph.num_vertices, kUnreachable);
  if (predecessor) predecessor->assign(graph.num_vertices, -1);
  VertexHeap heap(graph.num_vertices);
  for (int s : sources) {
    assert(s >= 0 && s < graph.num_vertices);
    (*distance)[s] = 0.f;
    heap.push(Key(0.f, s));
  }
  Run(graph, &heap, distance, predecessor, max_distance_m);
}

void DijkstraAddSource(const Graph& graph, int source, std::vector<float>* distance,
                       std::vector<int>* predecessor) {
  assert(source >= 0 && source < graph.num_vertices);
  (*distance)[source] = 0.f;
  if (predecessor) (*predecessor)[source] = -1;
  VertexHeap heap(graph.num_vertices);
  heap.push(Key(0.f, source));
  Run(graph, &heap, distance, predecessor);
}

std::vector<int> PathTo(const std::vector<int>& predecessor,
                        const std::vector<float>& distance, int v) {
  std::vector<int> path;
  if (v < 0 || distance[v] == kUnreachable) return path;
  for (int u = v; u >= 0; u = predecessor[u]) path.push_back(u);
  std::reverse(path.begin(), path.end());
  return path;
}

int ConnectedComponents(const Graph& graph, std::vector<int>* component) {
  component->assign(graph.num_vertices, -1);
  int n = 0;
  std::vector<int> stack;
  for (int s = 0; s < graph.num_vertices; ++s) {
    if ((*component)[s] >= 0) continue;
    (*component)[s] = n;
    stack.push_back(s);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int k = graph.offsets[v]; k < graph.offsets[v + 1]; ++k) {
        const int t = graph.targets[k];
        if ((*component)[t] < 0) {
          (*component)[t] = n;
          stack.push_back(t);
        }
      }
    }
    ++n;
  }
  return n;
}

}  // namespace mkpose
