#include "mkpose/mvs/refine.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "mkpose/geometry/body.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

void RefineOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(
      prefix + ".combine", &combine,
      "undirected edge kept when either (union) or both (intersection) directions pass",
      {"union", "intersection"});
  r->Add(prefix + ".rule_a", &rule_a,
         "sec. 2.2 rule a: reject labelled pairs not adjacent");
  r->Add(prefix + ".rule_b", &rule_b, "sec. 2.2 rule b: reject labelled -> unlabelled");
  r->Add(prefix + ".rule_c", &rule_c,
         "sec. 2.2 rule c: reject unlabelled -> labelled when another label is nearer");
  r->Add(prefix + ".rule_c_other", &rule_c_other,
         "rule c compares with the nearest neighbour of any different label (sec. 2.2) "
         "or only of an incompatible one",
         {"different", "incompatible"});
  r->Add(prefix + ".contact_fraction", &contact_fraction,
         "contact band (not in the paper): a labelled vertex more than this fraction "
         "of whose edges rule a rejects is a contact vertex; 0: none");
  r->Add(prefix + ".contact_edges", &contact_edges,
         "the edges contact vertices lose: all but the one to the nearest compatible "
         "vertex outside the band (leaf), those joining two of them (between), or all",
         {"leaf", "between", "all"});
}

bool RefineOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION(combine == "union" || combine == "intersection", combine,
                      "union or intersection");
  MKPOSE_CHECK_OPTION(rule_c_other == "different" || rule_c_other == "incompatible",
                      rule_c_other, "different or incompatible");
  MKPOSE_CHECK_OPTION(contact_fraction >= 0 && contact_fraction < 1, contact_fraction,
                      "in [0, 1): 0 off");
  MKPOSE_CHECK_OPTION(
      contact_edges == "leaf" || contact_edges == "between" || contact_edges == "all",
      contact_edges, "leaf, between or all");
  return true;
}

namespace {
enum Check : uint8_t { kAccepted = 0, kRuleA, kRuleB, kRuleC };
}

Graph RefineGraph(const Graph& naive, const std::vector<int>& labels,
                  const RefineOptions& options, RefineStats* stats) {
  std::string why;
  if (!options.Check(&why)) throw OptionError("mvs.refine: " + why);
  if (static_cast<int>(labels.size()) != naive.num_vertices)
    throw std::invalid_argument("RefineGraph: " + std::to_string(labels.size()) +
                                " labels for " + std::to_string(naive.num_vertices) +
                                " vertices");
  const int n = naive.num_vertices;
  std::vector<uint8_t> check(naive.targets.size(), kAccepted);
  RefineStats s;
  const float inf = std::numeric_limits<float>::infinity();
  const bool incompatible_only = options.rule_c_other == "incompatible";
  // Contact vertices (RefineOptions::contact_fraction): labelled, with more
  // than that fraction of their entries rejected by rule a.
  std::vector<uint8_t> contact(n, 0);
  for (int v = 0; v < n; ++v) {
    const int lv = labels[v];
    const int begin = naive.offsets[v], end = naive.offsets[v + 1];
    // Rule c: the nearest labelled neighbour (label l1, distance d1) and the
    // nearest one with any other label (d2).
    int l1 = 0;
    float d1 = inf, d2 = inf;
    if (lv == 0 && options.rule_c) {
      for (int e = begin; e < end; ++e) {
        const int ln = labels[naive.targets[e]];
        if (ln == 0) continue;
        const float w = naive.weights[e];
        if (ln == l1) {
          d1 = std::min(d1, w);
        } else if (w < d1) {
          if (l1 != 0) d2 = d1;  // the old nearest label becomes "another label"
          l1 = ln;
          d1 = w;
        } else {
          d2 = std::min(d2, w);
        }
      }
    }
    int rejected_a_here = 0;
    for (int e = begin; e < end; ++e) {
      const int ln = labels[naive.targets[e]];
      uint8_t c = kAccepted;
      if (lv != 0 && ln != 0) {
        // Rule a: "both ... labelled but not adjacent or do not belong to the same
        // segment" (different subjects too: FORMAT.md's invalid edge).
        if (options.rule_a && EdgeInvalid(lv, ln)) c = kRuleA;
      } else if (lv != 0) {
        // Rule b: "the vertex is labelled but its neighbour is unlabelled".
        if (options.rule_b) c = kRuleB;
      } else if (ln != 0 && options.rule_c) {
        // Rule c: "the distance between the two is greater than the distance
        // between the vertex and another labelled neighbour with a different label".
        float other = ln == l1 ? d2 : d1;
        if (incompatible_only) {
          other = inf;
          for (int f = begin; f < end; ++f) {
            const int lm = labels[naive.targets[f]];
            if (lm != 0 && EdgeInvalid(ln, lm)) other = std::min(other, naive.weights[f]);
          }
        }
        if (naive.weights[e] > other) c = kRuleC;
      }
      check[e] = c;
      switch (c) {
        case kAccepted:
          ++s.accepted_checks;
          break;
        case kRuleA:
          ++s.rejected_a;
          ++rejected_a_here;
          break;
        case kRuleB:
          ++s.rejected_b;
          break;
        case kRuleC:
          ++s.rejected_c;
          break;
      }
    }
    // Only a labelled vertex has rule a rejections.
    if (options.contact_fraction > 0 &&
        rejected_a_here > options.contact_fraction * (end - begin)) {
      contact[v] = 1;
      ++s.contact_vertices;
    }
  }
  const bool use_union = options.combine == "union";
  const bool between = options.contact_edges == "between";
  // "leaf": each contact vertex keeps the edge to its nearest neighbour outside
  // the band whose label is compatible with its own (the lowest index on a
  // tie), -1 when it has none. Such a neighbour is labelled and compatible, so
  // the rules pass that edge. No contact vertex is another's leaf target, so
  // every contact vertex ends with at most one edge: it hangs from its part,
  // and no path between two vertices outside the band runs through it.
  std::vector<int> leaf;
  if (options.contact_edges == "leaf") {
    leaf.assign(n, -1);
    for (int v = 0; v < n; ++v) {
      if (!contact[v]) continue;
      float nearest = inf;
      for (int e = naive.offsets[v]; e < naive.offsets[v + 1]; ++e) {
        const int t = naive.targets[e];
        // (A loop t == v is skipped too: v itself is a contact vertex.)
        if (contact[t] || labels[t] == 0 || EdgeInvalid(labels[v], labels[t])) continue;
        if (naive.weights[e] < nearest) {
          nearest = naive.weights[e];
          leaf[v] = t;
        }
      }
    }
  }
  // The reverse entry t -> v of each entry v -> t: rows are sorted, so
  // visiting v in order meets the entries u -> t (u < t) of each row t in
  // order too, and one cursor per row finds them (no search per entry). The
  // pair's decision is made at its lower end and left on the reverse entry
  // for the upper end (the bits above the rule).
  constexpr uint8_t kRule = 0x3f, kKeep = 0x40, kDrop = 0x80;
  std::vector<int> cursor(naive.offsets.begin(), naive.offsets.end() - 1);
  Graph out;
  out.num_vertices = n;
  out.offsets.assign(n + 1, 0);
  out.targets.reserve(naive.targets.size());
  out.weights.reserve(naive.weights.size());
  for (int v = 0; v < n; ++v) {
    for (int e = naive.offsets[v]; e < naive.offsets[v + 1]; ++e) {
      const int t = naive.targets[e];
      const bool here = (check[e] & kRule) == kAccepted;
      bool keep;
      if (t > v) {
        int& c = cursor[t];
        const int row_end = naive.offsets[t + 1];
        while (c < row_end && naive.targets[c] < v) ++c;
        const int r = c < row_end && naive.targets[c] == v ? c++ : -1;
        const bool there = r >= 0 && (check[r] & kRule) == kAccepted;
        keep = use_union ? (here || there) : (here && there);
        if (r >= 0) check[r] |= keep ? kKeep : kDrop;
      } else if (t == v) {
        keep = here;  // a loop is its own reverse
      } else if (check[e] & (kKeep | kDrop)) {
        keep = (check[e] & kKeep) != 0;
      } else {
        keep = use_union && here;  // no reverse entry: nothing passed there
      }
      const bool passed = keep;
      // leaf[] is -1 off the band, so a match means a band vertex's leaf edge.
      const bool hangs = !leaf.empty() && (leaf[v] == t || leaf[t] == v);
      if ((between ? contact[v] && contact[t] : contact[v] || contact[t]) && !hangs)
        keep = false;
      if (v < t) {
        ++s.naive_edges;
        if (keep) {
          ++s.refined_edges;
        } else if (passed) {
          ++s.contact_removed;
        } else if (labels[v] != 0 && labels[t] != 0) {
          ++s.removed_labelled_pairs;
        } else {
          ++s.removed_mixed_pairs;
        }
      }
      if (keep) {
        out.targets.push_back(t);
        out.weights.push_back(naive.weights[e]);
      }
    }
    out.offsets[v + 1] = static_cast<int>(out.targets.size());
  }
  if (stats != nullptr) *stats = s;
  return out;
}

Graph BuildRefinedGraph(const std::vector<Eigen::Vector3f>& points,
                        const std::vector<int>& labels, const GraphOptions& graph_options,
                        const RefineOptions& options, RefineStats* stats, Graph* naive) {
  std::string why;
  if (!graph_options.Check(&why)) throw OptionError("graph: " + why);
  Graph g = BuildNaiveGraph(points, graph_options);
  Graph refined = RefineGraph(g, labels, options, stats);
  if (naive != nullptr) *naive = std::move(g);
  return refined;
}

EdgeValidity CountEdgeValidity(const Graph& graph, const std::vector<int>& truth_labels) {
  if (static_cast<int>(truth_labels.size()) != graph.num_vertices)
    throw std::invalid_argument(
        "CountEdgeValidity: " + std::to_string(truth_labels.size()) + " labels for " +
        std::to_string(graph.num_vertices) + " vertices");
  EdgeValidity ev;
  for (int v = 0; v < graph.num_vertices; ++v)
    for (int e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const int t = graph.targets[e];
      if (t <= v) continue;
      ++ev.edges;
      const int a = truth_labels[v], b = truth_labels[t];
      if (a == 0 || b == 0)
        ++ev.unknown;
      else if (EdgeInvalid(a, b)) {
        ++ev.invalid;
        ++ev.invalid_by_contact[ContactIndex(a, b)];
      } else
        ++ev.valid;
    }
  return ev;
}

LabelAgreement CompareLabels(const std::vector<int>& labels,
                             const std::vector<int>& truth_labels) {
  if (labels.size() != truth_labels.size())
    throw std::invalid_argument("CompareLabels: " + std::to_string(labels.size()) +
                                " labels but " + std::to_string(truth_labels.size()) +
                                " truth labels");
  LabelAgreement a;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (truth_labels[i] == 0) continue;
    ++a.known;
    if (labels[i] == 0)
      ++a.unlabelled;
    else if (labels[i] == truth_labels[i])
      ++a.correct;
    else
      ++a.wrong;
  }
  return a;
}

namespace {
// The blob's subject: the most frequent among its points' known truth labels
// (the lowest index on a tie; 0 when none is known).
int BlobSubject(const std::vector<int>& truth_labels) {
  std::vector<int64_t> per_subject;
  for (int t : truth_labels) {
    if (t <= 0) continue;
    const size_t subject = static_cast<size_t>(SubjectOfLabel(t));
    if (per_subject.size() <= subject) per_subject.resize(subject + 1, 0);
    ++per_subject[subject];
  }
  return static_cast<int>(std::max_element(per_subject.begin(), per_subject.end()) -
                          per_subject.begin());
}
}  // namespace

std::vector<uint8_t> ContactVertices(const Graph& naive,
                                     const std::vector<int>& truth_labels) {
  const size_t n = truth_labels.size();
  if (static_cast<size_t>(naive.num_vertices) != n)
    throw std::invalid_argument("ContactVertices: " + std::to_string(n) +
                                " truth labels for " +
                                std::to_string(naive.num_vertices) + " vertices");
  // Each undirected edge once, at its lower end (the naive graph is
  // symmetric), as CountEdgeValidity counts them.
  std::vector<uint8_t> contact(n, 0);
  for (size_t v = 0; v < n; ++v)
    for (int e = naive.offsets[v]; e < naive.offsets[v + 1]; ++e) {
      const size_t t = static_cast<size_t>(naive.targets[e]);
      if (t > v && EdgeInvalid(truth_labels[v], truth_labels[t])) contact[v] = contact[t] = 1;
    }
  return contact;
}

BlobLabelAgreement::BlobLabelAgreement() {
  offset_by_segment_m.fill(std::numeric_limits<double>::quiet_NaN());
}

BlobLabelAgreement CompareBlobLabels(const std::vector<int>& labels,
                                     const std::vector<int>& truth_labels,
                                     const std::vector<uint8_t>& contact,
                                     const std::vector<Eigen::Vector3f>* points) {
  const size_t n = labels.size();
  if (truth_labels.size() != n || (!contact.empty() && contact.size() != n) ||
      (points != nullptr && points->size() != n))
    throw std::invalid_argument(
        "CompareBlobLabels: " + std::to_string(n) + " labels but " +
        std::to_string(truth_labels.size()) + " truth labels, " +
        std::to_string(contact.size()) + " contact flags and " +
        std::to_string(points != nullptr ? points->size() : n) + " points");
  const int blob_subject = BlobSubject(truth_labels);
  BlobLabelAgreement a;
  // Sums of the segments' own points and of the points labelled with them.
  std::array<Eigen::Vector3d, kNumSegments> own_sum, labelled_sum;
  own_sum.fill(Eigen::Vector3d::Zero());
  labelled_sum.fill(Eigen::Vector3d::Zero());
  for (size_t i = 0; i < n; ++i) {
    const int t = truth_labels[i];
    if (t <= 0) continue;
    ++a.total.known;
    const int segment = SegmentOfLabel(t);
    const bool own =
        SubjectOfLabel(t) == blob_subject && segment >= 1 && segment <= kNumSegments;
    const bool at_contact = !contact.empty() && contact[i];
    if (own) {
      ++a.known_by_segment[segment - 1];
      if (points != nullptr) own_sum[segment - 1] += (*points)[i].cast<double>();
    } else {
      ++a.other;
    }
    const int labelled = SegmentOfLabel(labels[i]);  // 0: unlabelled
    if (labelled >= 1 && labelled <= kNumSegments) {
      ++a.labelled_by_segment[labelled - 1];
      if (points != nullptr) labelled_sum[labelled - 1] += (*points)[i].cast<double>();
    }
    if (at_contact) ++a.contact_points;
    if (labels[i] == 0) {
      ++a.total.unlabelled;
    } else if (own && SegmentOfLabel(labels[i]) == segment) {
      ++a.total.correct;
      ++a.correct_by_segment[segment - 1];
      if (at_contact) ++a.contact_correct;
    } else {
      ++a.total.wrong;
      if (at_contact && (!own || EdgeInvalid(SegmentOfLabel(labels[i]), segment)))
        ++a.contact_incompatible;
    }
  }
  if (points != nullptr)
    for (int k = 0; k < kNumSegments; ++k)
      if (a.known_by_segment[k] > 0 && a.labelled_by_segment[k] > 0)
        a.offset_by_segment_m[k] =
            (labelled_sum[k] / static_cast<double>(a.labelled_by_segment[k]) -
             own_sum[k] / static_cast<double>(a.known_by_segment[k]))
                .norm();
  return a;
}

VoteErrorSources AttributeVoteErrors(const std::vector<int>& camera_votes,
                                     const std::vector<int>& camera_sources,
                                     size_t cameras, const std::vector<int>& truth,
                                     const std::vector<int>& previous_truth) {
  const size_t n = truth.size();
  if (camera_votes.size() != n * cameras || camera_sources.size() != n * cameras)
    throw std::invalid_argument(
        "AttributeVoteErrors: " + std::to_string(camera_votes.size()) + " votes and " +
        std::to_string(camera_sources.size()) + " sources for " + std::to_string(n) +
        " points and " + std::to_string(cameras) + " cameras");
  const int subject = BlobSubject(truth);
  const int previous_subject = BlobSubject(previous_truth);
  VoteErrorSources e;
  for (size_t i = 0; i < n; ++i) {
    const int t = truth[i];
    if (t <= 0) continue;
    const int segment = SegmentOfLabel(t);
    const bool own = SubjectOfLabel(t) == subject;
    for (size_t k = 0; k < cameras; ++k) {
      const int vote = camera_votes[i * cameras + k];
      if (vote == 0) continue;
      const int source = camera_sources[i * cameras + k];
      if (source < 0 || static_cast<size_t>(source) >= previous_truth.size())
        throw std::invalid_argument("AttributeVoteErrors: point " + std::to_string(i) +
                                    " has a vote from previous point " +
                                    std::to_string(source) + " of " +
                                    std::to_string(previous_truth.size()));
      ++e.votes;
      const int voted = SegmentOfLabel(vote);
      if (own && !EdgeInvalid(voted, segment)) continue;
      ++e.incompatible;
      // The previous point's truth: the point's own part (its label was
      // wrong), or another part whose label it carried rightly.
      const int p = previous_truth[source];
      if (p <= 0) continue;
      if (p == t)
        ++e.inherited;
      else if (SubjectOfLabel(p) == previous_subject && SegmentOfLabel(p) == voted)
        ++e.spilled;
    }
  }
  return e;
}

}  // namespace mkpose
