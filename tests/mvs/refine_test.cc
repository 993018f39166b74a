#include "mkpose/mvs/refine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <utility>

#include "mkpose/geodesic/dijkstra.h"
#include "mkpose/geometry/body.h"
#include "mkpose/util/error.h"

namespace mkpose {
namespace {

// A symmetric graph with sorted rows from undirected weighted edges.
Graph MakeGraph(int n, const std::vector<std::tuple<int, int, float>>& edges) {
  // A one-directional CSR, then its symmetric closure.
  std::vector<std::vector<std::pair<int, float>>> rows(n);
  for (const auto& [a, b, w] : edges) rows[a].emplace_back(b, w);
  Graph d;
  d.num_vertices = n;
  d.offsets.assign(n + 1, 0);
  for (int v = 0; v < n; ++v) {
    for (const auto& [t, w] : rows[v]) {
      d.targets.push_back(t);
      d.weights.push_back(w);
    }
    d.offsets[v + 1] = static_cast<int>(d.targets.size());
  }
  return Symmetrize(d);
}

bool HasEdge(const Graph& g, int a, int b) {
  for (int e = g.offsets[a]; e < g.offsets[a + 1]; ++e)
    if (g.targets[e] == b) return true;
  return false;
}

bool IsSymmetric(const Graph& g) {
  for (int v = 0; v < g.num_vertices; ++v)
    for (int e = g.offsets[v]; e < g.offsets[v + 1]; ++e)
      if (!HasEdge(g, g.targets[e], v)) return false;
  return true;
}

void ExpectCountsAddUp(const RefineStats& s) {
  EXPECT_EQ(s.accepted_checks + s.rejected_a + s.rejected_b + s.rejected_c,
            2 * s.naive_edges);
  EXPECT_EQ(s.refined_edges + s.removed_labelled_pairs + s.removed_mixed_pairs +
                s.contact_removed,
            s.naive_edges);
}

// sec. 2.2's three rules as written, without the contact vertices.
RefineOptions Paper() {
  RefineOptions o;
  o.contact_fraction = 0;
  return o;
}

TEST(RefineGraph, RuleARejectsLabelledPairsThatAreNeitherSameNorAdjacent) {
  // 0 Head - 1 Torso (adjacent: kept), 1 Torso - 2 LHand (not adjacent: rejected),
  // 2 LHand - 3 LHand (same: kept), 1 Torso - 4 subject 1's Torso (other subject).
  const Graph naive =
      MakeGraph(5, {{0, 1, 0.02f}, {1, 2, 0.02f}, {2, 3, 0.02f}, {1, 4, 0.02f}});
  const std::vector<int> labels = {kHead, kTorso, kLHand, kLHand, LabelOf(1, kTorso)};
  RefineStats s;
  const Graph refined = RefineGraph(naive, labels, Paper(), &s);
  EXPECT_TRUE(HasEdge(refined, 0, 1));
  EXPECT_FALSE(HasEdge(refined, 1, 2));
  EXPECT_TRUE(HasEdge(refined, 2, 3));
  EXPECT_FALSE(HasEdge(refined, 1, 4));
  EXPECT_TRUE(IsSymmetric(refined));
  EXPECT_EQ(s.naive_edges, 4);
  EXPECT_EQ(s.refined_edges, 2);
  EXPECT_EQ(s.rejected_a, 4);  // two edges, both directions
  EXPECT_EQ(s.rejected_b + s.rejected_c, 0);
  EXPECT_EQ(s.removed_labelled_pairs, 2);
  ExpectCountsAddUp(s);
  // Switched off, rule a keeps everything.
  RefineOptions off = Paper();
  off.rule_a = false;
  EXPECT_EQ(RefineGraph(naive, labels, off).num_edges(), 4);
}

TEST(RefineGraph, RuleBRejectsOneDirectionOnly) {
  // 0 labelled, 1 unlabelled: 0 -> 1 fails rule b, 1 -> 0 is accepted ("the
  // reverse is accepted however"): under the union the edge stays.
  const Graph naive = MakeGraph(2, {{0, 1, 0.03f}});
  const std::vector<int> labels = {kTorso, 0};
  RefineStats s;
  const Graph refined = RefineGraph(naive, labels, Paper(), &s);
  EXPECT_TRUE(HasEdge(refined, 0, 1));
  EXPECT_TRUE(HasEdge(refined, 1, 0));
  EXPECT_EQ(s.rejected_b, 1);
  EXPECT_EQ(s.accepted_checks, 1);
  EXPECT_EQ(s.refined_edges, 1);
  ExpectCountsAddUp(s);
  RefineOptions both = Paper();
  both.combine = "intersection";
  RefineStats si;
  EXPECT_EQ(RefineGraph(naive, labels, both, &si).num_edges(), 0);
  EXPECT_EQ(si.removed_mixed_pairs, 1);
  // Unlabelled pairs are always kept.
  EXPECT_EQ(RefineGraph(naive, {0, 0}, both).num_edges(), 1);
}

TEST(RefineGraph, RuleCKeepsTheNearestLabelOnly) {
  // Unlabelled vertex 0 with labelled neighbours: 1 Head at 2 cm, 2 LHand at 4 cm,
  // 3 Head at 4.5 cm (farther than the other label's 4 cm), 4 Head at 3 cm,
  // 5 LHand at exactly 2 cm (not greater than the nearest Head: accepted).
  const Graph naive = MakeGraph(
      6, {{0, 1, 0.02f}, {0, 2, 0.04f}, {0, 3, 0.045f}, {0, 4, 0.03f}, {0, 5, 0.02f}});
  std::vector<int> labels = {0, kHead, kLHand, kHead, kHead, kLHand};
  RefineStats s;
  Graph refined = RefineGraph(naive, labels, Paper(), &s);
  EXPECT_TRUE(HasEdge(refined, 0, 1));  // Head at 2 cm: the other label's nearest is 2 cm
  EXPECT_FALSE(HasEdge(refined, 0, 2));  // LHand at 4 cm > Head at 2 cm
  EXPECT_FALSE(HasEdge(refined, 0, 3));  // Head at 4.5 cm > LHand at 2 cm
  EXPECT_FALSE(HasEdge(refined, 0, 4));  // Head at 3 cm > LHand at 2 cm
  EXPECT_TRUE(HasEdge(refined, 0, 5));   // LHand at 2 cm, not greater than Head's 2 cm
  // Every labelled -> unlabelled direction fails rule b; the mixed edges that
  // stay do so by their unlabelled end's acceptance.
  EXPECT_EQ(s.rejected_b, 5);
  EXPECT_EQ(s.rejected_c, 3);
  EXPECT_EQ(s.refined_edges, 2);
  EXPECT_EQ(s.removed_mixed_pairs, 3);
  ExpectCountsAddUp(s);

  // Without vertex 5 the nearest other label for the Heads is LHand at 4 cm:
  // Head at 3 cm is kept, Head at 4.5 cm is not.
  labels[5] = kHead;
  refined = RefineGraph(naive, labels, Paper(), &s);
  EXPECT_TRUE(HasEdge(refined, 0, 4));
  EXPECT_FALSE(HasEdge(refined, 0, 3));
  EXPECT_FALSE(HasEdge(refined, 0, 2));  // LHand at 4 cm > Head at 2 cm

  // One label only: nothing for rule c to compare with.
  refined = RefineGraph(naive, {0, kHead, kHead, kHead, kHead, kHead}, Paper(), &s);
  EXPECT_EQ(refined.num_edges(), 5);
  EXPECT_EQ(s.rejected_c, 0);
}

TEST(RefineGraph, RuleCWithIncompatibleLabelsOnly) {
  // Unlabelled 0 between a Torso neighbour at 3 cm, a Pelvis one at 2 cm
  // (adjacent to the torso) and an RHand one at 4 cm.
  const Graph naive = MakeGraph(4, {{0, 1, 0.03f}, {0, 2, 0.02f}, {0, 3, 0.04f}});
  const std::vector<int> labels = {0, kTorso, kPelvis, kRHand};
  // As written: the torso edge goes (3 cm > the pelvis' 2 cm), and the hand's.
  Graph refined = RefineGraph(naive, labels, Paper());
  EXPECT_FALSE(HasEdge(refined, 0, 1));
  EXPECT_TRUE(HasEdge(refined, 0, 2));
  EXPECT_FALSE(HasEdge(refined, 0, 3));
  // Incompatible only: the torso is compared with the hand (4 cm) and stays;
  // the hand is compared with the pelvis (2 cm) and goes.
  RefineOptions o = Paper();
  o.rule_c_other = "incompatible";
  refined = RefineGraph(naive, labels, o);
  EXPECT_TRUE(HasEdge(refined, 0, 1));
  EXPECT_TRUE(HasEdge(refined, 0, 2));
  EXPECT_FALSE(HasEdge(refined, 0, 3));
  o.rule_c_other = "other";
  EXPECT_THROW(RefineGraph(naive, labels, o), OptionError);
}

TEST(RefineGraph, TouchingNonAdjacentSegmentsAreCut) {
  // A hand resting on the pelvis (sec. 1's self-contact): two rows of points
  // 2 cm apart, a naive radius graph joins them; with correct labels the
  // refined graph has no invalid edge and keeps every valid one.
  std::vector<Eigen::Vector3f> points;
  std::vector<int> labels;
  for (int i = 0; i < 20; ++i) {
    points.emplace_back(0.02f * i, 0, 1.0f);
    labels.push_back(kPelvis);
    points.emplace_back(0.02f * i, 0.02f, 1.0f);
    labels.push_back(kRHand);
  }
  GraphOptions go;
  go.search_radius_m = 0.035;
  const Graph naive = BuildNaiveGraph(points, go);
  const EdgeValidity before = CountEdgeValidity(naive, labels);
  ASSERT_GT(before.invalid, 0);
  RefineStats s;
  const Graph refined = RefineGraph(naive, labels, Paper(), &s);
  const EdgeValidity after = CountEdgeValidity(refined, labels);
  EXPECT_EQ(after.invalid, 0);
  EXPECT_EQ(after.valid, before.valid);
  EXPECT_EQ(s.naive_edges, naive.num_edges());
  EXPECT_EQ(s.refined_edges, refined.num_edges());
  EXPECT_TRUE(IsSymmetric(refined));
  ExpectCountsAddUp(s);
  // The one-call form gives the same graph.
  Graph naive_again;
  RefineStats s2;
  const Graph refined_again =
      BuildRefinedGraph(points, labels, go, Paper(), &s2, &naive_again);
  EXPECT_EQ(refined_again.targets, refined.targets);
  EXPECT_EQ(naive_again.targets, naive.targets);
  EXPECT_EQ(s2.rejected_a, s.rejected_a);
  // Weights are the naive ones.
  for (int v = 0; v < refined.num_vertices; ++v)
    for (int e = refined.offsets[v]; e < refined.offsets[v + 1]; ++e)
      EXPECT_FLOAT_EQ(refined.weights[e],
                      (points[v] - points[refined.targets[e]]).norm());
}

TEST(RefineGraph, AnEntryWithoutReverseStandsAlone) {
  // Rows 0: {1, 2}, 1: {0}, 2: {} -- 0 -> 2 has no reverse entry. 0 is labelled,
  // 1 and 2 are not: rule b rejects 0 -> 1 and 0 -> 2, 1 -> 0 passes.
  Graph g;
  g.num_vertices = 3;
  g.offsets = {0, 2, 3, 3};
  g.targets = {1, 2, 0};
  g.weights = {0.02f, 0.03f, 0.02f};
  const std::vector<int> labels = {kTorso, 0, 0};
  const Graph u = RefineGraph(g, labels, Paper());
  EXPECT_TRUE(HasEdge(u, 0, 1));  // the union: 1 -> 0 passed
  EXPECT_TRUE(HasEdge(u, 1, 0));
  EXPECT_FALSE(HasEdge(u, 0, 2));  // nothing passed
  RefineOptions both = Paper();
  both.combine = "intersection";
  EXPECT_EQ(RefineGraph(g, labels, both).num_edges(), 0);
  // Unlabelled: every entry passes; the lone one survives the intersection
  // only if its missing reverse counted as passed, which it must not.
  const Graph i0 = RefineGraph(g, {0, 0, 0}, both);
  EXPECT_TRUE(HasEdge(i0, 0, 1));
  EXPECT_TRUE(HasEdge(i0, 1, 0));
  EXPECT_FALSE(HasEdge(i0, 0, 2));
}

TEST(RefineGraph, SymmetricInSymmetricOut) {
  // Random symmetric graphs with random labels (some unlabelled, two subjects):
  // an undirected edge is kept or dropped as a whole under both combinations,
  // which fails as soon as an entry is paired with the wrong reverse.
  uint32_t state = 12345;
  auto next = [&state](uint32_t m) {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) % m;
  };
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 30 + static_cast<int>(next(40));
    std::vector<std::tuple<int, int, float>> edges;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (next(5) == 0) edges.emplace_back(a, b, 0.01f + 0.001f * static_cast<float>(next(40)));
    const Graph naive = MakeGraph(n, edges);
    std::vector<int> labels(n);
    for (int& l : labels) l = next(3) == 0 ? 0 : LabelOf(next(2), 1 + next(kNumSegments));
    for (const char* combine : {"union", "intersection"})
      for (double contact : {0.0, 0.1, 0.5})
        for (const char* edges : {"leaf", "between", "all"}) {
          RefineOptions o;
          o.combine = combine;
          o.contact_fraction = contact;
          o.contact_edges = edges;
          RefineStats s;
          const Graph refined = RefineGraph(naive, labels, o, &s);
          EXPECT_TRUE(IsSymmetric(refined)) << "trial " << trial << " " << combine;
          EXPECT_EQ(refined.num_edges(), s.refined_edges) << "trial " << trial;
          ExpectCountsAddUp(s);
          if (contact == 0) {
            EXPECT_EQ(s.contact_vertices + s.contact_removed, 0);
          }
        }
  }
}

// Two touching blocks, a "hand" resting on a "pelvis", with the vote's boundary
// one point off on each side: a pelvis point under the hand labelled RHand and
// a hand point labelled Pelvis (what a contact looks like in the votes).
struct Contact {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> truth, labels;
  int spur = -1, swapped = -1;  // the two mislabelled points
  Graph naive;
};

Contact MakeContact() {
  Contact c;
  // Blocks of 8 x 4 x 5 points 3 cm apart (the voxel leaf), the hand's lowest
  // layer 3 cm above the pelvis' top one: touching.
  for (int part = 0; part < 2; ++part)
    for (int z = 0; z < 5; ++z)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x) {
          c.points.emplace_back(0.03f * x, 0.03f * y, 0.03f * (z + 5 * part));
          c.truth.push_back(part == 0 ? kPelvis : kRHand);
        }
  c.labels = c.truth;
  auto index = [](int part, int x, int y, int z) { return part * 160 + z * 32 + y * 8 + x; };
  c.spur = index(0, 3, 1, 4);     // pelvis, top layer
  c.swapped = index(1, 5, 2, 0);  // hand, bottom layer
  c.labels[c.spur] = kRHand;
  c.labels[c.swapped] = kPelvis;
  GraphOptions go;
  go.search_radius_m = 0.05;  // the default: face and edge neighbours
  c.naive = BuildNaiveGraph(c.points, go);
  return c;
}

TEST(RefineGraph, TheContactBandIsCutThrough) {
  const Contact c = MakeContact();
  const EdgeValidity naive = CountEdgeValidity(c.naive, c.truth);
  ASSERT_GT(naive.invalid, 0);
  // sec. 2.2 as written: rule a cuts the labelled boundary, but the two
  // mislabelled points keep their edges to the other part's points that carry
  // their (wrong) label, and each such edge is a bridge across the contact.
  RefineStats paper_stats;
  const Graph paper = RefineGraph(c.naive, c.labels, Paper(), &paper_stats);
  const EdgeValidity p = CountEdgeValidity(paper, c.truth);
  EXPECT_GT(p.invalid, 0);
  EXPECT_EQ(paper_stats.contact_vertices + paper_stats.contact_removed, 0);
  // The default contact band: the two layers either side of the contact (and
  // the mislabelled points in them) have mixed neighbourhoods, the edges
  // between them go, so no bridge is left, and every band point keeps its
  // edges into its own part.
  RefineOptions o;
  o.contact_edges = "between";
  RefineStats s;
  const Graph refined = RefineGraph(c.naive, c.labels, o, &s);
  const EdgeValidity r = CountEdgeValidity(refined, c.truth);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_EQ(s.contact_vertices, 2 * 32);  // the pelvis' top layer, the hand's bottom one
  EXPECT_GT(s.contact_removed, 0);
  EXPECT_TRUE(IsSymmetric(refined));
  ExpectCountsAddUp(s);
  // Only the edges inside the band are lost: those of the layers next to it
  // and beyond all stay, and so do at least 90% of the valid edges.
  auto in_band = [&](int v) {
    const float z = c.points[v].z();
    return z > 0.11f && z < 0.16f;
  };
  int64_t band_passed = 0;  // band edges rule a lets through
  for (int v = 0; v < static_cast<int>(c.points.size()); ++v)
    for (int e = c.naive.offsets[v]; e < c.naive.offsets[v + 1]; ++e) {
      const int t = c.naive.targets[e];
      const bool both = in_band(v) && in_band(t), same = c.labels[v] == c.labels[t];
      if (both && same && v < t) ++band_passed;
      EXPECT_EQ(HasEdge(refined, v, t), !both && same) << v << " - " << t;
    }
  EXPECT_EQ(s.contact_removed, band_passed);
  EXPECT_GE(r.valid, 0.9 * naive.valid);

  // "all": a contact vertex loses every edge, so the band is isolated.
  RefineOptions all;
  all.contact_edges = "all";
  RefineStats sa;
  const Graph isolated = RefineGraph(c.naive, c.labels, all, &sa);
  EXPECT_EQ(CountEdgeValidity(isolated, c.truth).invalid, 0);
  EXPECT_EQ(sa.contact_vertices, s.contact_vertices);
  for (int v = 0; v < static_cast<int>(c.points.size()); ++v)
    if (in_band(v)) {
      EXPECT_EQ(isolated.offsets[v + 1] - isolated.offsets[v], 0) << v;
    }
  EXPECT_GT(sa.contact_removed, s.contact_removed);
  ExpectCountsAddUp(sa);

  // "leaf" (the default): each band point keeps one edge, to the point 3 cm
  // straight across from the band in its own part (its nearest neighbour
  // outside the band with its label); the two mislabelled points have no
  // such neighbour within the search radius and keep none. Outside the band
  // the graph is "all"'s.
  const RefineOptions leaf;
  ASSERT_EQ(leaf.contact_edges, "leaf");
  RefineStats sl;
  const Graph hung = RefineGraph(c.naive, c.labels, leaf, &sl);
  EXPECT_EQ(CountEdgeValidity(hung, c.truth).invalid, 0);
  EXPECT_EQ(sl.contact_vertices, s.contact_vertices);
  EXPECT_TRUE(IsSymmetric(hung));
  ExpectCountsAddUp(sl);
  for (int v = 0; v < static_cast<int>(c.points.size()); ++v) {
    const int degree = hung.offsets[v + 1] - hung.offsets[v];
    if (!in_band(v)) {
      for (int e = isolated.offsets[v]; e < isolated.offsets[v + 1]; ++e)
        EXPECT_TRUE(HasEdge(hung, v, isolated.targets[e])) << v;
      continue;
    }
    if (v == c.spur || v == c.swapped) {
      EXPECT_EQ(degree, 0) << v;
      continue;
    }
    ASSERT_EQ(degree, 1) << v;
    const int t = hung.targets[hung.offsets[v]];
    EXPECT_FALSE(in_band(t)) << v << " - " << t;
    EXPECT_EQ(c.labels[t], c.labels[v]) << v << " - " << t;
    EXPECT_NEAR((c.points[t] - c.points[v]).norm(), 0.03f, 1e-6f) << v << " - " << t;
  }
  EXPECT_EQ(sl.refined_edges, sa.refined_edges + (sl.contact_vertices - 2));
}

// Random graphs: under "leaf" every contact vertex has at most one edge, to
// its nearest neighbour outside the band with a compatible label (the lowest
// index on a tie), and it has that edge whenever such a neighbour exists;
// the edges between vertices outside the band are "all"'s, and so are the
// geodesic distances between them: a leaf carries no path.
TEST(RefineGraph, LeafHangsEachContactVertexFromOnePart) {
  uint32_t state = 777;
  auto next = [&state](uint32_t m) {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) % m;
  };
  const int kSegments[] = {kPelvis, kTorso, kLHand, kLForearm, kRHand};
  int contact_seen = 0, hung_seen = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 40 + static_cast<int>(next(40));
    std::vector<std::tuple<int, int, float>> edges;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (next(6) == 0)
          edges.emplace_back(a, b, 0.01f + 0.001f * static_cast<float>(next(40)));
    const Graph naive = MakeGraph(n, edges);
    std::vector<int> labels(n);
    for (int& l : labels) l = next(6) == 0 ? 0 : kSegments[next(5)];
    for (double fraction : {0.1, 0.4}) {
      RefineOptions o;
      o.contact_fraction = fraction;
      o.contact_edges = "all";
      const Graph all = RefineGraph(naive, labels, o);
      o.contact_edges = "leaf";
      RefineStats s;
      const Graph leaf = RefineGraph(naive, labels, o, &s);
      ASSERT_TRUE(IsSymmetric(leaf));
      ExpectCountsAddUp(s);
      // The contact vertices, as RefineOptions defines them.
      std::vector<bool> contact(n, false);
      int contacts = 0;
      for (int v = 0; v < n; ++v) {
        int rejected = 0;
        for (int e = naive.offsets[v]; e < naive.offsets[v + 1]; ++e)
          rejected += labels[v] != 0 && EdgeInvalid(labels[v], labels[naive.targets[e]]);
        contact[v] = rejected > fraction * naive.degree(v);
        contacts += contact[v];
      }
      ASSERT_EQ(s.contact_vertices, contacts);
      contact_seen += contacts;
      for (int v = 0; v < n; ++v) {
        if (!contact[v]) {
          for (int e = leaf.offsets[v]; e < leaf.offsets[v + 1]; ++e) {
            const int t = leaf.targets[e];
            if (!contact[t]) {
              EXPECT_TRUE(HasEdge(all, v, t)) << v << " - " << t;
            }
          }
          for (int e = all.offsets[v]; e < all.offsets[v + 1]; ++e)
            EXPECT_TRUE(HasEdge(leaf, v, all.targets[e]));
          continue;
        }
        int expected = -1;
        float nearest = 1e9f;
        for (int e = naive.offsets[v]; e < naive.offsets[v + 1]; ++e) {
          const int t = naive.targets[e];
          if (contact[t] || labels[t] == 0 || EdgeInvalid(labels[v], labels[t])) continue;
          if (naive.weights[e] < nearest) {
            nearest = naive.weights[e];
            expected = t;
          }
        }
        const int degree = leaf.degree(v);
        if (expected < 0) {
          EXPECT_EQ(degree, 0) << "trial " << trial << " vertex " << v;
        } else {
          ASSERT_EQ(degree, 1) << "trial " << trial << " vertex " << v;
          EXPECT_EQ(leaf.targets[leaf.offsets[v]], expected) << "trial " << trial;
          ++hung_seen;
        }
      }
      // Geodesic distances between vertices outside the band.
      for (int source = 0; source < n; source += 7) {
        if (contact[source]) continue;
        std::vector<float> d_leaf, d_all;
        Dijkstra(leaf, {source}, &d_leaf);
        Dijkstra(all, {source}, &d_all);
        for (int v = 0; v < n; ++v)
          if (!contact[v]) {
            EXPECT_EQ(d_leaf[v], d_all[v]) << source << " -> " << v;
          }
      }
    }
  }
  // The random graphs do exercise the band and the leaves.
  EXPECT_GT(contact_seen, 100);
  EXPECT_GT(hung_seen, 50);
}

// A mislabelled contact vertex that has a neighbour with its (wrong) label
// beyond the band keeps that one edge: FORMAT.md calls it invalid and the
// statistics count it, but it ends in a leaf, so no path runs through it.
TEST(RefineGraph, AMislabelledLeafIsCountedButCarriesNoPath) {
  // Pelvis 0 (with pads 5-7) and 1, hand 3 (pads 8-10) and 2, and 4: a pelvis
  // point the vote labelled RHand, touching both parts.
  enum { P0, P1, H2, H3, S4, P5, P6, P7, H8, H9, H10 };
  const Graph naive = MakeGraph(11, {{P0, P5, 0.03f},
                                     {P0, P6, 0.03f},
                                     {P0, P7, 0.03f},
                                     {P0, P1, 0.03f},
                                     {P0, S4, 0.03f},
                                     {H3, H8, 0.03f},
                                     {H3, H9, 0.03f},
                                     {H3, H10, 0.03f},
                                     {H3, H2, 0.03f},
                                     {H3, S4, 0.04f},
                                     {P1, H2, 0.03f},
                                     {P1, S4, 0.03f},
                                     {H2, S4, 0.03f}});
  std::vector<int> truth(11, kPelvis), labels(11, kPelvis);
  for (int v : {H2, H3, H8, H9, H10}) truth[v] = labels[v] = kRHand;
  labels[S4] = kRHand;
  RefineOptions o;
  o.contact_fraction = 0.25;  // P1 (2 of 3 rejected), H2 (1 of 3), S4 (2 of 4)
  RefineStats s;
  const Graph leaf = RefineGraph(naive, labels, o, &s);
  EXPECT_EQ(s.contact_vertices, 3);
  EXPECT_TRUE(HasEdge(leaf, P1, P0));
  EXPECT_TRUE(HasEdge(leaf, H2, H3));
  EXPECT_TRUE(HasEdge(leaf, S4, H3));  // the mislabelled one's leaf
  EXPECT_FALSE(HasEdge(leaf, H2, S4));
  EXPECT_EQ(leaf.degree(S4), 1);
  EXPECT_EQ(CountEdgeValidity(leaf, truth).invalid, 1);
  o.contact_edges = "all";
  EXPECT_EQ(CountEdgeValidity(RefineGraph(naive, labels, o), truth).invalid, 0);
  // The distances between the points outside the band are "all"'s.
  std::vector<float> d_leaf, d_all;
  Dijkstra(leaf, {P0}, &d_leaf);
  Dijkstra(RefineGraph(naive, labels, o), {P0}, &d_all);
  for (int v : {P5, P6, P7, H3, H8, H9, H10}) EXPECT_EQ(d_leaf[v], d_all[v]) << v;
}

TEST(RefineGraph, ContactNeedsMoreThanTheFraction) {
  // Torso vertex 0 with five neighbours, one of them an LHand (rule a): 1 of 5
  // is not more than 0.2, so it is no contact vertex; at 0.19 it is, and so
  // is the hand vertex (its one edge rejected).
  const Graph naive = MakeGraph(
      6, {{0, 1, 0.02f}, {0, 2, 0.02f}, {0, 3, 0.02f}, {0, 4, 0.02f}, {0, 5, 0.02f}});
  const std::vector<int> labels = {kTorso, kLHand, kTorso, kTorso, kTorso, kTorso};
  RefineOptions o;
  o.contact_edges = "all";
  o.contact_fraction = 0.2;
  RefineStats s;
  EXPECT_EQ(RefineGraph(naive, labels, o, &s).num_edges(), 4);
  EXPECT_EQ(s.contact_vertices, 1);  // the hand: nothing left to remove
  EXPECT_EQ(s.contact_removed, 0);
  o.contact_fraction = 0.19;
  EXPECT_EQ(RefineGraph(naive, labels, o, &s).num_edges(), 0);
  EXPECT_EQ(s.contact_vertices, 2);
  EXPECT_EQ(s.contact_removed, 4);
  ExpectCountsAddUp(s);
  // "between": the torso vertex' neighbours are no contact vertices, so it
  // keeps its edges to them.
  o.contact_edges = "between";
  EXPECT_EQ(RefineGraph(naive, labels, o, &s).num_edges(), 4);
  EXPECT_EQ(s.contact_vertices, 2);
  EXPECT_EQ(s.contact_removed, 0);
  // The band is what rule a rejects: with rule a off there is none, although
  // vertex 0 still touches a non-adjacent segment.
  o.contact_edges = "all";
  o.rule_a = false;
  EXPECT_EQ(RefineGraph(naive, labels, o, &s).num_edges(), 5);
  EXPECT_EQ(s.contact_vertices, 0);
  // An unlabelled vertex between non-adjacent labels is never one: rules b
  // and c decide its edges (rule c keeps the nearest label's, 1 cm here).
  o.rule_a = true;
  const Graph mixed = MakeGraph(3, {{0, 1, 0.01f}, {0, 2, 0.02f}});
  EXPECT_EQ(RefineGraph(mixed, {0, kLHand, kTorso}, o, &s).num_edges(), 1);
  EXPECT_EQ(s.contact_vertices, 0);
}

TEST(RefineGraph, BadInput) {
  const Graph naive = MakeGraph(2, {{0, 1, 0.03f}});
  EXPECT_THROW(RefineGraph(naive, {1}, {}), std::invalid_argument);
  RefineOptions bad;
  bad.combine = "xor";
  EXPECT_THROW(RefineGraph(naive, {1, 2}, bad), OptionError);
  for (double f : {-0.1, 1.0, std::nan("")}) {
    RefineOptions c;
    c.contact_fraction = f;
    try {
      RefineGraph(naive, {1, 2}, c);
      ADD_FAILURE() << "contact_fraction " << f << " accepted";
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find("contact_fraction"), std::string::npos) << e.what();
    }
  }
  RefineOptions edges;
  edges.contact_edges = "some";
  EXPECT_THROW(RefineGraph(naive, {1, 2}, edges), OptionError);
  EXPECT_THROW(CountEdgeValidity(naive, {}), std::invalid_argument);
  EXPECT_THROW(CompareLabels({1}, {}), std::invalid_argument);
}

TEST(CountEdgeValidity, FormatDefinition) {
  const Graph g = MakeGraph(4, {{0, 1, 1}, {1, 2, 1}, {2, 3, 1}, {0, 3, 1}});
  // Head-Torso valid, Torso-RFoot invalid, RFoot-unknown, Head-unknown.
  const EdgeValidity ev = CountEdgeValidity(g, {kHead, kTorso, kRFoot, 0});
  EXPECT_EQ(ev.edges, 4);
  EXPECT_EQ(ev.valid, 1);
  EXPECT_EQ(ev.invalid, 1);
  EXPECT_EQ(ev.unknown, 2);
}

TEST(CountEdgeValidity, InvalidEdgesAreSplitByContact) {
  // LHand on the pelvis twice, LHand-RHand once, a hand of subject 0 on
  // subject 1's torso once; the LHand-LForearm and Pelvis-Pelvis edges are valid.
  const int lh = LabelOf(0, kLHand), pel = LabelOf(0, kPelvis), rh = LabelOf(0, kRHand),
            other = LabelOf(1, kTorso), lfa = LabelOf(0, kLForearm);
  const Graph g =
      MakeGraph(6, {{0, 1, 1}, {0, 5, 1}, {0, 2, 1}, {2, 3, 1}, {0, 4, 1}, {1, 5, 1}});
  const EdgeValidity ev = CountEdgeValidity(g, {lh, pel, rh, other, lfa, pel});
  EXPECT_EQ(ev.invalid, 4);
  EXPECT_EQ(ev.invalid_by_contact[ContactIndex(lh, pel)], 2);
  EXPECT_EQ(ev.invalid_by_contact[ContactIndex(pel, lh)], 2);  // either order
  EXPECT_EQ(ev.invalid_by_contact[ContactIndex(lh, rh)], 1);
  EXPECT_EQ(ev.invalid_by_contact[0], 1);  // two subjects
  int64_t sum = 0;
  for (int64_t n : ev.invalid_by_contact) sum += n;
  EXPECT_EQ(sum, ev.invalid);
  EXPECT_EQ(ContactName(ContactIndex(lh, pel)), "Pelvis-LHand");
  EXPECT_EQ(ContactName(ContactIndex(LabelOf(0, kRForearm), LabelOf(0, kLForearm))),
            "LForearm-RForearm");
  EXPECT_EQ(ContactName(ContactIndex(rh, other)), "two subjects");
}

TEST(CompareLabels, CountsOverKnownTruth) {
  const LabelAgreement a = CompareLabels({kHead, kTorso, 0, kHead, kHead},
                                         {kHead, kHead, kHead, 0, LabelOf(1, kHead)});
  EXPECT_EQ(a.known, 4);
  EXPECT_EQ(a.correct, 1);
  EXPECT_EQ(a.wrong, 2);
  EXPECT_EQ(a.unlabelled, 1);
}

// The vote labels a blob as subject 0; the truth says whose each point is.
// Worker 2's blob (truth subject 1): its own points count by segment, a point
// of worker 1 reaching into it is wrong whatever its label.
TEST(CompareBlobLabels, ComparesSegmentsWithinTheBlobsSubject) {
  const int a = LabelOf(1, kLHand), b = LabelOf(1, kTorso), other = LabelOf(0, kLHand);
  const BlobLabelAgreement r = CompareBlobLabels(
      {kLHand, kTorso, kTorso, 0, kLHand, kHead}, {a, b, a, a, other, 0});
  EXPECT_EQ(r.total.known, 5);
  EXPECT_EQ(r.total.correct, 2);  // the hand and the torso point
  EXPECT_EQ(r.total.wrong, 2);    // the hand labelled torso, worker 1's hand
  EXPECT_EQ(r.total.unlabelled, 1);
  EXPECT_EQ(r.other, 1);
  EXPECT_EQ(r.known_by_segment[kLHand - 1], 3);
  EXPECT_EQ(r.correct_by_segment[kLHand - 1], 1);
  EXPECT_EQ(r.known_by_segment[kTorso - 1], 1);
  EXPECT_EQ(r.correct_by_segment[kTorso - 1], 1);
  EXPECT_EQ(r.known_by_segment[kHead - 1], 0);  // truth 0: not counted
  // Labelled: the points with a truth label whose label names the segment,
  // worker 1's hand among them; the head label is on a point without truth.
  EXPECT_EQ(r.labelled_by_segment[kLHand - 1], 2);
  EXPECT_EQ(r.labelled_by_segment[kTorso - 1], 2);
  EXPECT_EQ(r.labelled_by_segment[kHead - 1], 0);
  // Without points there are no offsets.
  EXPECT_TRUE(std::isnan(r.offset_by_segment_m[kLHand - 1]));
}

// The offset is the distance between the centroid of the points labelled
// with a segment and the centroid of the segment's own points: a hand whose
// label spilled onto a forearm point 30 cm away moves its labelled centroid.
TEST(CompareBlobLabels, OffsetIsBetweenTheLabelledAndTheTrueCentroids) {
  const std::vector<Eigen::Vector3f> points = {
      {0.00f, 0, 1}, {0.02f, 0, 1}, {0.30f, 0, 1}, {0.32f, 0, 1}};
  // Truth: hand, hand, forearm, forearm. The vote: hand, hand, hand, forearm.
  const BlobLabelAgreement r =
      CompareBlobLabels({kLHand, kLHand, kLHand, kLForearm},
                        {kLHand, kLHand, kLForearm, kLForearm}, {}, &points);
  EXPECT_EQ(r.labelled_by_segment[kLHand - 1], 3);
  EXPECT_EQ(r.correct_by_segment[kLHand - 1], 2);
  // Labelled hand centroid x = 0.32 / 3, true hand centroid x = 0.01.
  EXPECT_NEAR(r.offset_by_segment_m[kLHand - 1], 0.32 / 3 - 0.01, 1e-6);
  // The forearm keeps one of its points: its centroid moves 1 cm.
  EXPECT_NEAR(r.offset_by_segment_m[kLForearm - 1], 0.01, 1e-6);
  // A segment nobody has or nobody is labelled with: no offset.
  EXPECT_TRUE(std::isnan(r.offset_by_segment_m[kHead - 1]));
  const BlobLabelAgreement none = CompareBlobLabels(
      {0, 0, kLForearm, kLForearm}, {kLHand, kLHand, kLForearm, kLForearm}, {}, &points);
  EXPECT_TRUE(std::isnan(none.offset_by_segment_m[kLHand - 1]));
  EXPECT_NEAR(none.offset_by_segment_m[kLForearm - 1], 0.0, 1e-9);
  const std::vector<Eigen::Vector3f> three(points.begin(), points.end() - 1);
  EXPECT_THROW(CompareBlobLabels({kLHand, kLHand, kLHand, kLForearm},
                                 {kLHand, kLHand, kLForearm, kLForearm}, {}, &three),
               std::invalid_argument);
}

// Contact points are the ends of the naive edges the truth calls invalid: a
// hand lying on the pelvis (0-1), the rest of the pelvis (2) is not one.
TEST(CompareBlobLabels, ContactsAreTheEndsOfInvalidEdgesOnly) {
  Graph g;
  g.num_vertices = 4;
  g.offsets = {0, 1, 3, 5, 6};
  g.targets = {1, 0, 2, 1, 3, 2};
  g.weights = {1, 1, 1, 1, 1, 1};
  // Truth: hand, pelvis, pelvis, thigh. The vote calls the hand point pelvis
  // (the other side of the contact) and the touched pelvis point pelvis.
  const std::vector<int> truth = {kLHand, kPelvis, kPelvis, kLThigh};
  const std::vector<uint8_t> contact = ContactVertices(g, truth);
  EXPECT_EQ(contact, (std::vector<uint8_t>{1, 1, 0, 0}));
  const BlobLabelAgreement c =
      CompareBlobLabels({kPelvis, kPelvis, kLHand, kLThigh}, truth, contact);
  EXPECT_EQ(c.contact_points, 2);
  EXPECT_EQ(c.contact_correct, 1);
  EXPECT_EQ(c.contact_incompatible, 1);
  // A forearm label on the hand point is wrong but adjacent: not incompatible.
  const BlobLabelAgreement adjacent =
      CompareBlobLabels({kLForearm, kPelvis, 0, 0}, truth, contact);
  EXPECT_EQ(adjacent.contact_correct, 1);
  EXPECT_EQ(adjacent.contact_incompatible, 0);
  // Without contact flags there are no contact points.
  EXPECT_EQ(CompareBlobLabels({kPelvis, kPelvis, kLHand, kLThigh}, truth).contact_points,
            0);
  EXPECT_THROW(CompareBlobLabels({kHead}, {kHead}, contact), std::invalid_argument);
  EXPECT_THROW(ContactVertices(g, {kHead}), std::invalid_argument);
}

TEST(CompareBlobLabels, NoTruthCountsNothingAndSizesMustMatch) {
  const BlobLabelAgreement r = CompareBlobLabels({kHead, kTorso}, {0, 0});
  EXPECT_EQ(r.total.known, 0);
  EXPECT_EQ(r.known_by_segment[kHead - 1], 0);
  EXPECT_THROW(CompareBlobLabels({kHead}, {}), std::invalid_argument);
}

// Two cameras, four current points (truth: hand, hand, pelvis, thigh) and
// four previous ones (truth: hand, pelvis, pelvis, unknown). Each vote names
// the previous point it came from.
TEST(AttributeVoteErrors, InheritedSpilledAndTheRest) {
  const std::vector<int> truth = {kLHand, kLHand, kPelvis, kLThigh};
  const std::vector<int> previous_truth = {kLHand, kPelvis, kPelvis, 0};
  // votes[i * 2 + k], sources[i * 2 + k].
  const std::vector<int> votes = {
      kPelvis, kLForearm,  // hand: pelvis from a hand point labelled pelvis
                           // (inherited); forearm (adjacent, not counted)
      kPelvis, 0,          // hand: pelvis from a pelvis point (spilled); no vote
      kPelvis, kLHand,     // pelvis: right; hand from a pelvis point (inherited)
      kHead, kLThigh};     // thigh: head from an unknown point (the rest); right
  const std::vector<int> sources = {0, 0, 1, -1, 2, 1, 3, 3};
  const VoteErrorSources e =
      AttributeVoteErrors(votes, sources, 2, truth, previous_truth);
  EXPECT_EQ(e.votes, 7);
  EXPECT_EQ(e.incompatible, 4);
  EXPECT_EQ(e.inherited, 2);
  EXPECT_EQ(e.spilled, 1);
  // A point of another subject than the blob's is wrong whatever its vote;
  // its own previous point, of that subject, passes it on: inherited.
  const int other = LabelOf(1, kLHand);
  const VoteErrorSources o = AttributeVoteErrors({kLHand, 0, kPelvis, 0}, {0, -1, 1, -1},
                                                 2, {other, kPelvis}, {other, kPelvis});
  EXPECT_EQ(o.votes, 2);
  EXPECT_EQ(o.incompatible, 1);
  EXPECT_EQ(o.inherited, 1);
  // Points without truth are not counted.
  EXPECT_EQ(AttributeVoteErrors({kHead}, {0}, 1, {0}, {kPelvis}).votes, 0);
  // Sizes must match, and a vote must name a previous point.
  EXPECT_THROW(AttributeVoteErrors({kHead}, {0}, 2, {kHead}, {kHead}),
               std::invalid_argument);
  EXPECT_THROW(AttributeVoteErrors({kHead}, {0, 0}, 1, {kHead}, {kHead}),
               std::invalid_argument);
  EXPECT_THROW(AttributeVoteErrors({kPelvis}, {3}, 1, {kHead}, {kHead}),
               std::invalid_argument);
  EXPECT_THROW(AttributeVoteErrors({kPelvis}, {-1}, 1, {kHead}, {kHead}),
               std::invalid_argument);
  EXPECT_THROW(
      AttributeVoteErrors({kHead}, {1}, 1, {kHead}, {kHead}),  // a right vote too
      std::invalid_argument);
}

}  // namespace
}  // namespace mkpose
