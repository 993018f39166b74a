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

// A 4-ary min-heap of keys (shallower than a binary one: fewer levels of
// cache misses per pop, four children compared in one cache line).
class KeyHeap {
 public:
  void reserve(size_t n) { h_.reserve(n); }
  bool empty() const { return h_.empty(); }
  uint64_t top() const { return h_[0]; }
  void push(uint64_t key) {
    size_t i = h_.size();
    h_.push_back(key);
    while (i > 0) {
      const size_t parent = (i - 1) / 4;
      if (h_[parent] <= key) break;
      h_[i] = h_[parent];
      i = parent;
    }
    h_[i] = key;
  }
  void pop() {
    const uint64_t key = h_.back();
    h_.pop_back();
    const size_t n = h_.size();
    if (n == 0) return;
    size_t i = 0;
    while (true) {
      const size_t first = 4 * i + 1;
      if (first >= n) break;
      size_t best = first;
      const size_t last = std::min(first + 4, n);
      for (size_t c = first + 1; c < last; ++c)
        if (h_[c] < h_[best]) best = c;
      if (h_[best] >= key) break;
      h_[i] = h_[best];
      i = best;
    }
    h_[i] = key;
  }

 private:
  std::vector<uint64_t> h_;
};

void Run(const Graph& g, KeyHeap* heap, std::vector<float>* distance,
         std::vector<int>* predecessor, float max_distance = kUnreachable) {
  std::vector<float>& d = *distance;
  while (!heap->empty()) {
    const uint64_t key = heap->top();
    heap->pop();
    const float dv = KeyDistance(key);
    const int v = KeyVertex(key);
    if (dv > max_distance) break;
    if (dv > d[v]) continue;  // stale entry (lazy deletion)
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
  KeyHeap heap;
  heap.reserve(graph.num_vertices + graph.targets.size() / 4);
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
  KeyHeap heap;
  heap.reserve(graph.num_vertices / 4);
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
