// The refined geodesic distance graph (sec. 2.2): the naive graph's edges
// checked against the MVS labels, and the edge statistics of sec. 3.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mkpose/geodesic/graph.h"
#include "mkpose/geometry/body.h"

namespace mkpose {

class OptionRegistry;

struct RefineOptions {
  // The rules are checked per direction (vertex -> neighbour). "union": an
  // undirected edge is kept when either direction passes, which is what sec. 2.2's
  // "(the reverse is accepted however)" of rule b means; "intersection": both
  // directions must pass (then rule b alone removes every labelled-unlabelled edge).
  std::string combine = "union";
  // Switches for ablations; sec. 2.2 applies all three.
  bool rule_a = true;
  bool rule_b = true;
  bool rule_c = true;
  // Rule c's "another labelled neighbour with a different label": "different"
  // (sec. 2.2 as written: any other label) or "incompatible" (only labels that
  // would make the edge invalid, neither the same nor adjacent segment; keeps
  // valid edges between an unlabelled point and two adjacent segments).
  std::string rule_c_other = "different";
  // Not in the paper: the contact band. A labelled vertex more than
  // contact_fraction of whose naive edges rule a rejects is a contact vertex
  // (0: none, sec. 2.2 as written). Rule a cuts an edge only where the labels
  // of its two ends differ, and near a contact the vote's boundary between the
  // touching parts is a point or two off the true one (a thigh point under the
  // fingertips labelled LHand, a hand point labelled pelvis), so the edges
  // between such a point and the other part's points, which carry the same
  // label, pass the rules and bridge the contact. Both ends of such a bridge
  // have a mixed neighbourhood: contact vertices, or a mislabelled contact
  // vertex and a rightly labelled point beyond the band. contact_edges says
  // which edges contact vertices lose:
  //   "leaf" (default): all but one, the edge to the nearest neighbour outside
  //   the band whose label is compatible with its own. Every contact vertex
  //   then hangs from one part by one edge (or none), so no path between two
  //   points outside the band runs through the band: the geodesic distances
  //   there are those of "all", while the band's points stay in the graph for
  //   the extrema and the rings (a fingertip on the hip stays the hand's tip).
  //   The one edge of a mislabelled contact vertex is still an invalid edge,
  //   and is counted as one, but it ends in a leaf and carries no path.
  //   "between": the edges joining two contact vertices, so the band is cut
  //   through while each of its points stays joined to its own part's
  //   interior; a mislabelled contact vertex keeps its edges to the other
  //   part's points beyond the band, the bridges that are left.
  //   "all": every edge of a contact vertex, so the band is isolated (its
  //   points, alone, fall out of AGEX) and a limb lying on another loses the
  //   points it touches with: the fingertips, the underside of a forearm.
  // Synthetic hand_on_hip / arms_cross, 3 s, seeds 1-24 (mean over seeds,
  // seeds above 20%; all-joint p90 error vs Vicon; mkpose compare on the
  // sets for the posture; measured before mvs.hands and
  // mvs.label.hand_keep_margin_m, which bring arms_cross to 20.8% on seeds
  // 1-48, docs/EXPERIMENTS.md):
  //                         invalid kept             valid kept  all-joint p90
  //   off (sec. 2.2 rules)  46.3% (24) / 68.0% (24)  >= 98.3%
  //   between, 0.1          20.7% (9) / 44.8% (24)   >= 97.5%    11.8 / 15.3 cm
  //   leaf, 0.1              8.0% (0) / 35.5% (22)   >= 95.0%    11.7 / 16.6 cm
  //   all, 0.1               4.6% (0) / 25.3% (16)   >= 93.4%    13.1 / 17.8 cm
  // (the naive graph: 15.2 / 22.1 cm). Against "between", "leaf" keeps fewer
  // invalid edges on all 24 hand_on_hip seeds (at most 16.4%) and on 15 of 24
  // arms_cross ones (6 more), and no head, hand or foot figure is worse beyond
  // chance on either scenario (sign test, mkpose compare's tolerances): on
  // hand_on_hip the posture is the same but for the left wrist's p90 (4.5 ->
  // 6.2 cm on 11 of 24 seeds), on arms_cross the all-joint p90 is better on
  // 7 seeds and worse on 13 (p = 0.26), the figure's usual swing there, where
  // a hand lost or kept at the crossing decides a seed. "all" cuts more on
  // arms_cross, but costs the posture: on hand_on_hip the resting arm's elbow
  // p90 9.0 -> 18.0 cm and both shoulders' p90 +4-5 cm on 20 of 24 seeds. On
  // arms_cross with "leaf" nearly all the kept invalid edges join two points
  // outside the band, one of them on a region the vote labelled wholesale as
  // the part it touches (the left hand as the right upper arm): a posture
  // error, not a bridge the band could cut. With the previous blob's truth
  // labels (mvs.label.previous_source=truth, the vote alone) "leaf" keeps
  // 2-5%, "between" 7-13%, "all" 1-4%, the rules alone 18-30% (seeds 1-12).
  // 0.08 since the surface fit became the default (skeleton/fit.h): with it,
  // 0.06 / 0.07 / 0.08 / 0.1 keep 22.7 / 22.2 / 21.0 / 24.5% on arms_cross
  // (seeds 1-48, without the wrist pull; docs/EXPERIMENTS.md), differences
  // smaller than those between seeds; the figures above were measured at 0.1,
  // the default before.
  double contact_fraction = 0.08;
  std::string contact_edges = "leaf";
  void Register(OptionRegistry* registry, const std::string& prefix);
  bool Check(std::string* why) const;
};

// Counts per graph. Edges are undirected; the rule counters count directed
// checks (each naive edge is checked once from each end), so that
// rejected_a + rejected_b + rejected_c + accepted_checks == 2 * naive_edges.
struct RefineStats {
  int64_t naive_edges = 0;
  int64_t refined_edges = 0;
  int64_t accepted_checks = 0;
  int64_t rejected_a =
      0;  // both labelled, neither the same nor adjacent segment (or subject)
  int64_t rejected_b = 0;  // vertex labelled, neighbour unlabelled
  int64_t rejected_c = 0;  // vertex unlabelled, a nearer neighbour has another label
  // Undirected edges removed, by the kind of pair: both labelled (rule a) or one
  // labelled (rules b and c together, under "union" rule c decides).
  int64_t removed_labelled_pairs = 0;
  int64_t removed_mixed_pairs = 0;
  // RefineOptions::contact_fraction: the contact vertices, and the undirected
  // edges the rules passed that RefineOptions::contact_edges removed
  // (refined + removed_labelled + removed_mixed + contact_removed == naive).
  int64_t contact_vertices = 0;
  int64_t contact_removed = 0;
};

// sec. 2.2 on a naive graph (symmetric, rows sorted: as BuildNaiveGraph makes
// it) whose weights are the Euclidean distances; labels are LabelOf() values per
// vertex, 0 unlabelled. The result is symmetric with the naive weights, so it
// can replace the naive graph for the next frame's extrema (the feedback loop).
Graph RefineGraph(const Graph& naive, const std::vector<int>& labels,
                  const RefineOptions& options, RefineStats* stats = nullptr);

// The naive graph of `points` (geodesic/graph.h BuildNaiveGraph: the same
// neighbour search, sec. 2.2 "for each vertex, we search neighbouring vertices")
// refined; `naive` (optional) gets the naive graph for the statistics.
Graph BuildRefinedGraph(const std::vector<Eigen::Vector3f>& points,
                        const std::vector<int>& labels, const GraphOptions& graph_options,
                        const RefineOptions& options, RefineStats* stats = nullptr,
                        Graph* naive = nullptr);

// FORMAT.md's edge validity against truth labels (LabelOf() values, 0 unknown),
// counted over the undirected edges of a symmetric graph.
struct EdgeValidity {
  int64_t edges = 0;
  int64_t invalid = 0;  // geometry/body.h EdgeInvalid
  int64_t valid = 0;    // both ends known and compatible
  int64_t unknown = 0;  // an end with truth label 0
  ContactCounts invalid_by_contact{};  // `invalid` split by ContactIndex
};
EdgeValidity CountEdgeValidity(const Graph& graph, const std::vector<int>& truth_labels);

// MVS labels against truth labels, over the points whose truth is known.
struct LabelAgreement {
  int64_t known = 0;
  int64_t correct = 0;
  int64_t wrong = 0;
  int64_t unlabelled = 0;  // MVS label 0
};
LabelAgreement CompareLabels(const std::vector<int>& labels,
                             const std::vector<int>& truth_labels);

// One blob's MVS labels against its points' truth, segment by segment. The
// vote labels a blob as one subject (LabelOf(0, segment)), while truth labels
// say which subject each point belongs to: the blob's subject is the one most
// of its known points belong to (the lowest index on a tie). A point of that
// subject is correct when its MVS segment is its truth segment; a point of
// another subject is wrong whatever its label (and is counted in `other`, not
// per segment). Per segment: index segment - 1, over the blob subject's points.
// With `contact` (ContactVertices), the same at the self-contacts, where
// issue 6 is decided. `contact_incompatible`: the contact points whose MVS
// label is neither their truth segment nor an adjacent one (or that belong to
// another subject than the blob's): the labels that let rule a pass an
// invalid edge or cut a valid one. `labelled_by_segment`: the points with a
// truth label whose MVS label names the segment (whatever their truth), so
// correct / labelled is the segment's precision and correct / known its
// recall. With `points` (one per label), `offset_by_segment_m`: how far the
// centroid of those labelled points lies from the centroid of the segment's
// own points (NaN when either set is empty, or without `points`), where a
// label that went over to a neighbouring part shows first.
struct BlobLabelAgreement {
  LabelAgreement total;
  int64_t other = 0;  // known points of another subject
  std::array<int64_t, kNumSegments> known_by_segment{};
  std::array<int64_t, kNumSegments> labelled_by_segment{};
  std::array<int64_t, kNumSegments> correct_by_segment{};
  std::array<double, kNumSegments> offset_by_segment_m;
  int64_t contact_points = 0, contact_correct = 0, contact_incompatible = 0;
  BlobLabelAgreement();
};
BlobLabelAgreement CompareBlobLabels(
    const std::vector<int>& labels, const std::vector<int>& truth_labels,
    const std::vector<uint8_t>& contact = {},
    const std::vector<Eigen::Vector3f>* points = nullptr);

// Where the vote's wrong votes came from, against the truth labels of the
// current blob (`truth`) and of the previous one (`previous_truth`). A vote is
// camera k's label camera_votes[i * cameras + k] for current point i, taken
// from previous point camera_sources[i * cameras + k] (VoteResult). Over the
// votes for points with a truth label: `incompatible` name a segment neither
// the point's truth segment nor an adjacent one (or the point belongs to
// another subject than the blob's, BlobSubject), the votes that let rule a
// keep an invalid edge or cut a valid one. Of those, `inherited` came from a
// previous point of the point's own truth segment, so that point's label was
// already wrong (the labelling of the previous blob); `spilled` came from a
// previous point whose label was its truth, on another part (the flow or the
// nearest-point match crossed from one part to the other); the rest, from a
// wrongly labelled point of another part or one without a truth label.
struct VoteErrorSources {
  int64_t votes = 0, incompatible = 0, inherited = 0, spilled = 0;
};
VoteErrorSources AttributeVoteErrors(const std::vector<int>& camera_votes,
                                     const std::vector<int>& camera_sources,
                                     size_t cameras, const std::vector<int>& truth,
                                     const std::vector<int>& previous_truth);

// The self-contact points of a blob: 1 for each vertex with an edge of
// `naive` (symmetric, as BuildNaiveGraph makes it) that the truth calls
// invalid (CountEdgeValidity's test), 0 elsewhere.
std::vector<uint8_t> ContactVertices(const Graph& naive,
                                     const std::vector<int>& truth_labels);

}  // namespace mkpose
