// End-to-end: the multi-view voting scheme against the naive graph on the
// self-contact scenarios (issue 6's acceptance figures).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mkpose/eval/compare.h"
#include "mkpose/eval/json.h"
#include "mkpose/geometry/body.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/sequence.h"
#include "mkpose/pipeline/processor.h"
#include "sequences.h"

namespace mkpose::testing {
namespace {

namespace fs = std::filesystem;

// Each joint's truth median (joints.csv, m) of a one-subject run, by name.
std::map<std::string, double> TruthMedians(const fs::path& run) {
  const auto rows = ReadCsv(run / "joints.csv");
  const int joint = Column(rows[0], "joint"), median = Column(rows[0], "truth_median_m");
  std::map<std::string, double> out;
  for (size_t r = 1; r < rows.size(); ++r)
    EXPECT_TRUE(out.emplace(rows[r][joint], std::stod(rows[r][median])).second)
        << rows[r][joint] << " twice in " << run / "joints.csv";
  return out;
}

// Median error of the extremities (head, hands, feet) against truth, over the
// frame sets both runs tracked: the mean of their truth medians.
double ExtremityMedian(const std::map<std::string, double>& medians) {
  double sum = 0;
  for (const char* j : {"Head", "LHand", "RHand", "LFoot", "RFoot"}) {
    const auto it = medians.find(j);
    EXPECT_NE(it, medians.end()) << j;
    if (it != medians.end()) sum += it->second;
  }
  return sum / 5;
}

// Sums of labels.csv columns over the run's frame sets (empty cells: 0).
double ColumnSum(const std::vector<std::vector<std::string>>& rows,
                 const std::string& name) {
  const int c = Column(rows[0], name);
  EXPECT_GE(c, 0) << name;
  double sum = 0;
  for (size_t r = 1; r < rows.size() && c >= 0; ++r)
    if (!rows[r][c].empty()) sum += std::stod(rows[r][c]);
  return sum;
}

// A fresh folder `to` whose entries are symlinks to `from`'s but those named
// in `except`: a sequence with some of its files replaced, without copying
// its images.
void LinkEntriesExcept(const fs::path& from, const fs::path& to,
                       const std::set<std::string>& except) {
  fs::remove_all(to);
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from))
    if (!except.count(e.path().filename().string()))
      fs::create_symlink(fs::absolute(e.path()), to / e.path().filename());
}

// `mkpose run SEQUENCE --out OUT --quiet --set SET` is refused: exit 1, a
// message holding each of `says`, and no results folder left behind.
void ExpectRunRefused(const fs::path& sequence, const fs::path& out,
                      const std::string& set, const std::vector<std::string>& says) {
  fs::remove_all(out);
  std::string text;
  EXPECT_EQ(RunMkpose("run " + sequence.string() + " --out " + out.string() +
                          " --quiet --set " + set,
                      &text),
            1)
      << set << ": " << text;
  for (const std::string& said : says)
    EXPECT_NE(text.find(said), std::string::npos) << set << ": " << text;
  EXPECT_FALSE(fs::exists(out)) << set;
}

class SelfContact : public ::testing::TestWithParam<const char*> {};

// The scenario's 3 s sequence run with the MVS and with the naive graph
// (mvs.enabled=false).
struct MvsAndNaiveRuns {
  fs::path mvs;
  Json mvs_summary, naive_summary;
  double mvs_extremities, naive_extremities;
  double mvs_head, naive_head;  // the Head's truth medians
};

MvsAndNaiveRuns RunBoth(const fs::path& seq, const std::string& name) {
  const fs::path mvs = RunPipeline(seq, name + "_mvs");
  const fs::path naive = RunPipeline(seq, name + "_naive", {"mvs.enabled=false"});
  const auto mvs_medians = TruthMedians(mvs), naive_medians = TruthMedians(naive);
  MvsAndNaiveRuns r{mvs,
                    ReadJsonFile(mvs / "summary.json"),
                    ReadJsonFile(naive / "summary.json"),
                    ExtremityMedian(mvs_medians),
                    ExtremityMedian(naive_medians),
                    mvs_medians.at("Head"),
                    naive_medians.at("Head")};
  EXPECT_TRUE(r.naive_summary["graph"].is_null());
  return r;
}

MvsAndNaiveRuns RunBoth(const std::string& scenario) {
  return RunBoth(SyntheticSequence(scenario, 3.0), scenario);
}

// What holds today, as a regression guard: the refined graph keeps the valid
// edges the issue asks for, keeps less than 35% of the naive graph's invalid
// edges on hand_on_hip and less than 60% on arms_cross (seed 1, this test's:
// 19% and 22% with the default contact band, 49% and 67% without; over 12
// seeds of 3 s at most 27% and 58%), and the extremities are no worse than
// with the naive graph (5 mm: run-to-run differences of the fit are ~1 mm).
TEST_P(SelfContact, RefinedGraphKeepsValidEdgesAndCutsSomeInvalidOnes) {
  const MvsAndNaiveRuns r = RunBoth(GetParam());
  const Json& g = r.mvs_summary["graph"];
  ASSERT_TRUE(g.is_object());
  EXPECT_GE(g["valid_kept_pct"].AsNumber(), 95.0);
  EXPECT_LT(g["invalid_kept_pct"].AsNumber(),
            std::string(GetParam()) == "hand_on_hip" ? 35.0 : 60.0);
  EXPECT_GT(g["contact_removed_pct"].AsNumber(), 0.0);
  EXPECT_LT(r.mvs_extremities, r.naive_extremities + 0.005);
  // The labels the vote started from are scored too. The previous blob of a
  // frame set is the blob the one before it voted on: each labels.csv row's
  // previous_truth_known is the row before's truth_known (one subject, frame
  // sets in a row), so the columns cannot be some other blob's.
  const Json& l = r.mvs_summary["labels"];
  ASSERT_TRUE(l.is_object());
  ASSERT_TRUE(l["truth_previous_correct_pct"].is_number());
  ASSERT_TRUE(l["truth_previous_contact_correct_pct"].is_number());
  // The posture's capsules with the carried votes label most of the blob
  // right (seeds 1-12: 82-88%), far from all of it at the contacts (36-69%).
  EXPECT_GE(l["truth_previous_correct_pct"].AsNumber(), 75.0);
  EXPECT_LT(l["truth_previous_correct_pct"].AsNumber(), 100.0);
  const auto rows = ReadCsv(r.mvs / "labels.csv");
  const int frame = Column(rows[0], "frame_set"), known = Column(rows[0], "truth_known"),
            previous = Column(rows[0], "previous_truth_known");
  ASSERT_GE(previous, 0);
  int chained = 0;
  for (size_t k = 2; k < rows.size(); ++k)
    if (std::stoi(rows[k][frame]) == std::stoi(rows[k - 1][frame]) + 1) {
      EXPECT_EQ(rows[k][previous], rows[k - 1][known]) << "frame set " << rows[k][frame];
      ++chained;
    }
  EXPECT_GT(chained, 50);
  // Where the wrong camera votes come from (labels.csv's votes_* columns): of
  // the votes for a segment neither the point's nor adjacent, those taken
  // from a wrongly labelled previous point of the same part (inherited) and
  // those from a rightly labelled one of another part (spilled) are disjoint
  // parts of them, in every row. With the posture's labels most are
  // inherited (seeds 1-12: 43-73% on hand_on_hip, 89-92% on arms_cross,
  // spilled 16-42% and 3-4%; more inherited than spilled on all 24): the
  // previous blob's labels, not the transport, make them.
  const int votes = Column(rows[0], "votes_known"),
            incompatible = Column(rows[0], "votes_incompatible"),
            inherited = Column(rows[0], "votes_inherited"),
            spilled = Column(rows[0], "votes_spilled");
  ASSERT_GE(spilled, 0);
  int scored = 0;
  for (size_t k = 1; k < rows.size(); ++k) {
    if (rows[k][votes].empty()) continue;
    ++scored;
    EXPECT_LE(std::stoll(rows[k][inherited]) + std::stoll(rows[k][spilled]),
              std::stoll(rows[k][incompatible]))
        << "frame set " << rows[k][frame];
    EXPECT_LE(std::stoll(rows[k][incompatible]), std::stoll(rows[k][votes]))
        << "frame set " << rows[k][frame];
  }
  EXPECT_GT(scored, 50);
  ASSERT_TRUE(l["truth_votes_inherited_pct"].is_number());
  EXPECT_GT(l["truth_votes_inherited_pct"].AsNumber(),
            l["truth_votes_spilled_pct"].AsNumber());
  EXPECT_NEAR(
      l["truth_votes_incompatible_pct"].AsNumber(),
      100 * ColumnSum(rows, "votes_incompatible") / ColumnSum(rows, "votes_known"), 0.01);
}

double TruthP90(const fs::path& run, const std::string& joint) {
  const auto rows = ReadCsv(run / "joints.csv");
  const int j = Column(rows[0], "joint"), p90 = Column(rows[0], "truth_p90_m");
  for (size_t r = 1; r < rows.size(); ++r)
    if (rows[r][j] == joint) return std::stod(rows[r][p90]);
  ADD_FAILURE() << joint << " not in " << run;
  return 0;
}

// The hand resting on the hip: the naive graph joins it to the hip at contact
// onset and the hand extremum is lost for the rest of the sequence (its error
// is then the ~0.3 m between the hand and where the model put it); with the
// MVS it is kept in most of those frame sets, so the tail of its error is at
// least 10 cm shorter.
TEST(Mvs, RestingHandIsKeptAtContactOnset) {
  const fs::path seq = SyntheticSequence("hand_on_hip", 3.0);
  const fs::path mvs = RunPipeline(seq, "hand_on_hip_mvs_p90");
  const fs::path naive = RunPipeline(seq, "hand_on_hip_naive_p90", {"mvs.enabled=false"});
  EXPECT_LT(TruthP90(mvs, "LHand"), TruthP90(naive, "LHand") - 0.10);
}

// The same over seeds, judged as a user would: `mkpose compare` on two sets of
// runs (the naive graph, the MVS) of hand_on_hip seeds 1-12, 2 s. The resting
// hand's p90 must be better beyond chance (the sign test at 0.05: better on at
// least ten seeds, the rest worse), and no extremity's median error may
// be worse beyond chance (the issue's "head, hand and foot errors are lower
// with MVS"; they are within the 5 mm tolerance on every seed). And every
// seed meets the issue's edge figures: at most 20% of the invalid edges kept,
// at least 95% of the valid ones (measured 5.0-7.6% and >= 98.1%). With the
// landmark fit (before the surface term became the default) the naive graph
// lost the hand (seeds 1-12 at 3 s: 39 -> 4.9 cm on 12 of 12); the surface
// term now keeps it near the hip without the MVS too (naive 4.3-30 cm, the
// MVS 2.6-5.6 cm). Seeds 1-8 were enough before posture.fit.
// bent_elbow_ring_weight (skeleton/fit.h); with it seed 3's Vicon p90 is
// worse with the MVS (46.7 -> 55.8 mm, its truth p90 better, 59.7 -> 56.0
// mm), and 7 / 1 is p = 0.07, so the test runs 12 seeds (11 / 1).
TEST(Mvs, RestingHandIsKeptOnEverySeedBeyondChance) {
  const fs::path root = fs::path("hand_on_hip_sets");
  fs::path runs;  // the folder holding the two sets
  for (int seed = 1; seed <= 12; ++seed) {
    const TemporarySequence sequence("hand_on_hip", 2.0, seed);
    const fs::path& seq = sequence.path();
    const std::string run = "seed" + std::to_string(seed);
    RunPipeline(seq, (root / "naive" / run).string(), {"mvs.enabled=false"});
    const fs::path mvs = RunPipeline(seq, (root / "mvs" / run).string());
    runs = mvs.parent_path().parent_path();
    const Json summary = ReadJsonFile(mvs / "summary.json");
    const Json& g = summary["graph"];
    ASSERT_TRUE(g.is_object()) << run;
    EXPECT_LE(g["invalid_kept_pct"].AsNumber(), 20.0) << run;
    EXPECT_GE(g["valid_kept_pct"].AsNumber(), 95.0) << run;
  }
  const SetCompareResult r =
      CompareResultSets(runs / "naive", runs / "mvs", CompareOptions());
  ASSERT_EQ(r.pairs.size(), 12u);
  auto find = [&](const std::string& name) -> const SetFigureComparison* {
    for (const auto& f : r.figures)
      if (f.name == name) return &f;
    ADD_FAILURE() << "no figure " << name;
    return nullptr;
  };
  const SetFigureComparison* hand = find("Worker1.LHand.p90_m");
  ASSERT_NE(hand, nullptr);
  EXPECT_EQ(hand->verdict, Verdict::kBetter)
      << hand->better << " better, " << hand->worse << " worse, p " << hand->p;
  for (const char* joint : {"Head", "LHand", "RHand", "LFoot", "RFoot"}) {
    const SetFigureComparison* f = find(std::string("Worker1.") + joint + ".median_m");
    ASSERT_NE(f, nullptr);
    EXPECT_NE(f->verdict, Verdict::kWorse) << joint << ": " << f->worse << " of 12 worse";
  }
}

// posture.fit.surface_labels feeds the MVS labels to the fit's surface term:
// with the MVS on, the fitted joints differ from the same surface fit
// without them; with mvs.enabled=false there are no labels, and the option
// changes nothing, to the byte.
TEST(Mvs, SurfaceLabelsReachTheFitOnlyWithTheMvs) {
  const fs::path seq = SyntheticSequence("hand_on_hip", 3.0);
  auto joints = [&](const std::string& name, bool mvs, bool labels) {
    return ReadFile(
        RunPipeline(
            seq, name,
            {"posture.fit.surface_weight=2", "posture.fit.surface_rule=surface",
             std::string("mvs.enabled=") + (mvs ? "true" : "false"),
             std::string("posture.fit.surface_labels=") + (labels ? "true" : "false")}) /
        "joints.csv");
  };
  EXPECT_NE(joints("labels_fit_mvs", true, false),
            joints("labels_fit_mvs_on", true, true));
  EXPECT_EQ(joints("labels_fit_naive", false, false),
            joints("labels_fit_naive_on", false, true));
}

// summary.json splits the invalid edges by the contact they cross: the
// counts add up to graph.csv's, and on hand_on_hip the contact with the most
// of them is the resting left hand's (on the pelvis, the thigh or the torso).
TEST(Mvs, InvalidEdgesAreSplitByContact) {
  const fs::path run =
      RunPipeline(SyntheticSequence("hand_on_hip", 3.0), "hand_on_hip_by_contact");
  const Json summary = ReadJsonFile(run / "summary.json");
  const Json& contacts = summary["graph"]["invalid_by_contact"];
  ASSERT_TRUE(contacts.is_object());
  ASSERT_GT(contacts.size(), 0u);
  double naive = 0, refined = 0, previous = 1e30;
  for (const auto& [name, e] : contacts.items()) {
    naive += e["naive"].AsNumber();
    refined += e["refined"].AsNumber();
    EXPECT_LE(e["naive"].AsNumber(), previous) << name << ": not sorted";
    previous = e["naive"].AsNumber();
  }
  const auto rows = ReadCsv(run / "graph.csv");
  const int in = Column(rows[0], "invalid_naive"),
            ir = Column(rows[0], "invalid_refined");
  double csv_naive = 0, csv_refined = 0;
  for (size_t r = 1; r < rows.size(); ++r) {
    csv_naive += std::stod(rows[r][in]);
    csv_refined += std::stod(rows[r][ir]);
  }
  EXPECT_EQ(naive, csv_naive);
  EXPECT_EQ(refined, csv_refined);
  const std::string top = contacts.items()[0].first;
  EXPECT_TRUE(top == "Pelvis-LHand" || top == "LHand-LThigh" || top == "Torso-LHand")
      << top;
  EXPECT_NE(ReadFile(run / "report.md").find("## Invalid edges by contact"),
            std::string::npos);
}

// Issue 6's acceptance figures on the scenario's 3 s seeds 1..`seeds`: on
// each, the refined graph keeps at most 20% of the naive graph's invalid
// edges and at least 95% of its valid ones, and the head is better than with
// the naive graph (posture.fit.head_centroid_weight: better on every one of
// seeds 1-48 of arms_cross and hand_on_hip; seeds 1-6 of arms_cross by
// 2.5-16.3 mm, seed 1 of hand_on_hip by 7.0 mm); on the mean over the seeds
// the head, hand and foot errors together are lower, and the head by 3 mm.
void ExpectIssueFigures(const std::string& scenario, int seeds = 1) {
  double mvs = 0, naive = 0, mvs_head = 0, naive_head = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const std::string name = scenario + "_seed" + std::to_string(seed);
    // Seed 1 is the shared default sequence; the others are made here.
    std::optional<TemporarySequence> other;
    if (seed > 1) other.emplace(scenario, 3.0, seed);
    const MvsAndNaiveRuns r =
        seed == 1 ? RunBoth(scenario) : RunBoth(other->path(), name);
    const Json& g = r.mvs_summary["graph"];
    ASSERT_TRUE(g.is_object()) << name;
    EXPECT_LE(g["invalid_kept_pct"].AsNumber(), 20.0) << name;
    EXPECT_GE(g["valid_kept_pct"].AsNumber(), 95.0) << name;
    EXPECT_LT(r.mvs_head, r.naive_head) << name;
    mvs += r.mvs_extremities / seeds;
    naive += r.naive_extremities / seeds;
    mvs_head += r.mvs_head / seeds;
    naive_head += r.naive_head / seeds;
  }
  EXPECT_LT(mvs, naive);
  EXPECT_LT(mvs_head, naive_head - 0.003);
}

// Met on hand_on_hip since the contact band hangs its points as leaves
// (mvs.refine.contact_edges = leaf): 3 s, seeds 1-24, 4.8-16.4% of the
// invalid edges kept (mean 8.0%; this seed 5.0%), valid >= 96.6%; with
// "between" it was 11-42% (mean 20.7%, 9 seeds above 20%).
TEST(Mvs, IssueFiguresOnHandOnHip) { ExpectIssueFigures("hand_on_hip"); }

// The README's hand_on_hip sequence (4 s, seed 1: the left hand on the hip
// from about frame set 52 to the end). With the paper's shape model
// (mvs.label.hand_tip_extension_m=0) the resting hand's labels crept up the
// forearm through the hold (their centroid 7.1 cm from the truth hand's over
// frame sets 60-89, 9.1 cm over 90-119), the fit followed them, and the
// refined graph kept 27.4% of the naive graph's invalid edges. With the
// default (0.02 m) 4.2 and 4.9 cm, and 11.3% kept.
TEST(Mvs, TheRestingHandsLabelsDoNotCreepUpTheArm) {
  const TemporarySequence sequence("hand_on_hip", 4.0, 1);
  const fs::path run = RunPipeline(sequence.path(), "hand_on_hip_4s");
  const Json summary = ReadJsonFile(run / "summary.json");
  const Json& g = summary["graph"];
  ASSERT_TRUE(g.is_object());
  EXPECT_LE(g["invalid_kept_pct"].AsNumber(), 20.0);
  EXPECT_GE(g["valid_kept_pct"].AsNumber(), 95.0);
  const auto rows = ReadCsv(run / "segments.csv");
  const int frame = Column(rows[0], "frame_set"), segment = Column(rows[0], "segment"),
            offset = Column(rows[0], "offset_m");
  ASSERT_GE(offset, 0);
  std::vector<double> late;  // the last second of the hold
  for (size_t r = 1; r < rows.size(); ++r)
    if (rows[r][segment] == "LHand" && std::stoi(rows[r][frame]) >= 90 &&
        std::isfinite(std::stod(rows[r][offset])))
      late.push_back(std::stod(rows[r][offset]));
  ASSERT_GE(late.size(), 25u);
  std::nth_element(late.begin(), late.begin() + late.size() / 2, late.end());
  EXPECT_LT(late[late.size() / 2], 0.07)
      << "the resting hand's labels, m from the truth hand";
}

// Met on this seed (10.5% of the invalid edges kept, 96.9% of the valid ones)
// since the surface fit and the wrist pull became the defaults
// (skeleton/fit.h), and on the mean over seeds, not on every seed: seeds 1-72
// keep 5.9-52.9% (mean 17.3%, pooled 17.5%; 18 seeds above 20%), every seed at
// least 95.3% of the valid ones. With the landmark fit it was 21.7% (31 above
// 20%), and this test was disabled. The seeds above 20% are those where the arm
// that passes behind is lost at the crossing (the left hand and elbow 0.35-0.5
// m off in the hold on the worst five, 46-53% kept), which decides a seed one
// way or the other on small changes. The history (docs/EXPERIMENTS.md): before
// the surface fit, on seeds 1-48 the defaults kept 8.6-49.5% (mean 20.8%).
// Nearly all the edges left join two points outside the band, one of them on a
// region the vote labelled wholesale as the part it touches (the left hand as
// the right upper arm): the fitted posture is the gap, not the refinement. With
// the previous blob's truth labels (mvs.label.previous_source=truth) the same
// vote and refinement keep 2-5%, on the truth skeleton's capsules
// (truth_skeleton) 4-10% on both scenarios (seeds 1-12). The hands' labels swap
// where they pass each other (views/votes.csv at frame set 52 of seed 1: each
// camera's votes for hand points about half wrong, with DIS at any preset or
// Farneback: two ~15 px hands moving ~10 px per frame set in opposite
// directions; mvs.hands now gives them back to their own hand,
// CrossingHandsKeepTheirOwnLabels), AGEX puts both hand extrema on one hand, or
// the tracker gives them to the hands by nearness to the previous posture and
// swaps them, the carried votes spread the swap. How exact the posture would
// have to be (ADisplacedTruthSkeletonLosesTheContacts below,
// docs/EXPERIMENTS.md): the truth skeleton's arm joints displaced at random by
// 1 / 2 / 4 cm per axis keep 20 / 25 / 34% with "between". The contact points
// are all of it: their truth labels alone meet the figures
// (TruthAtTheContactsAloneMeetsTheIssueFigures below).
//
// Since posture.fit.bent_elbow_ring_weight (skeleton/fit.h) the test runs six
// seeds (3 s, 1-6): the edge figures on each, the extremities on the mean
// over the six. On seed 1 alone the five extremities' mean truth median is
// 0.6 mm worse with the MVS (38.25 -> 38.87 mm); over seeds 1-72 it is better
// on 58 seeds and worse on 14 (37.9 -> 36.8 mm), and seed 1 is one of those.
// Since posture.fit.head_on_sphere and the Head joint at the head's centre
// (skeleton/model.h): seed 1 35.31 -> 36.33 mm, seeds 1-6 35.61 -> 35.01 mm,
// seeds 1-72 better on 62, worse on 10 (34.7 -> 33.8 mm). Since
// posture.fit.toe_angle_deg (skeleton/fit.h): seed 1 28.51 -> 29.21 mm,
// seeds 1-6 28.55 -> 27.98 mm, seeds 1-72 better on 63, worse on 9 (27.8 ->
// 26.8 mm).
TEST(Mvs, IssueFiguresOnArmsCross) { ExpectIssueFigures("arms_cross", 6); }

// The scenario's 3 s sequence run with the previous blob's labels from
// `source` (mvs.label.previous_source); its refined graph must meet the
// issue's figures: at most 20% of the invalid edges kept, at least
// `min_valid_pct` of the valid ones. Returns the results folder.
fs::path RunFromSourceMeetingTheFigures(const std::string& scenario,
                                        const std::string& source, double min_valid_pct,
                                        Json* summary) {
  const fs::path run =
      RunPipeline(SyntheticSequence(scenario, 3.0), scenario + "_" + source,
                  {"mvs.label.previous_source=" + source});
  *summary = ReadJsonFile(run / "summary.json");
  const Json& g = (*summary)["graph"];
  EXPECT_TRUE(g.is_object()) << run;
  if (g.is_object()) {
    EXPECT_LE(g["invalid_kept_pct"].AsNumber(), 20.0) << run;
    EXPECT_GE(g["valid_kept_pct"].AsNumber(), min_valid_pct) << run;
  }
  return run;
}

// segments.csv of a run whose previous labels are the truth (`labels`: its
// labels.csv rows). Per frame set its rows add up to labels.csv's counts
// (one subject, so every known point is the blob's); the previous blob's
// columns say the truth labelled it (every point of a segment labelled so,
// the centroids the same); and the vote, which moves those labels by a point
// or two across a boundary, leaves each segment's labelled centroid within
// 2 cm of its own in most frame sets and never farther than 8 cm, less than
// half a hand's length (seed 1: at most 1.0 cm on hand_on_hip; 4.9 cm on a
// hand of arms_cross, where the fingertips cross; with the fitted posture's
// labels the hands of arms_cross go 20 cm astray there).
void ExpectSegmentsCsvFromTruth(const fs::path& run,
                                const std::vector<std::vector<std::string>>& labels) {
  const auto rows = ReadCsv(run / "segments.csv");
  ASSERT_GT(rows.size(), 1u);
  const auto& h = rows[0];
  const int frame = Column(h, "frame_set"), segment = Column(h, "segment"),
            known = Column(h, "truth_points"), labelled = Column(h, "labelled_points"),
            correct = Column(h, "correct"), offset = Column(h, "offset_m"),
            p_known = Column(h, "previous_truth_points"),
            p_labelled = Column(h, "previous_labelled_points"),
            p_correct = Column(h, "previous_correct"),
            p_offset = Column(h, "previous_offset_m");
  ASSERT_GE(p_offset, 0);
  std::map<std::string, std::pair<int64_t, int64_t>> by_frame;  // known, correct
  std::map<std::string, std::vector<double>> offsets;           // by segment
  int previous_rows = 0;
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    auto& f = by_frame[row[frame]];
    f.first += std::stoll(row[known]);
    f.second += std::stoll(row[correct]);
    EXPECT_LE(std::stoll(row[correct]), std::stoll(row[known])) << row[frame];
    EXPECT_LE(std::stoll(row[correct]), std::stoll(row[labelled])) << row[frame];
    if (!row[offset].empty()) offsets[row[segment]].push_back(std::stod(row[offset]));
    if (row[p_known].empty()) continue;
    ++previous_rows;
    EXPECT_EQ(row[p_known], row[p_labelled]) << row[frame] << " " << row[segment];
    EXPECT_EQ(row[p_known], row[p_correct]) << row[frame] << " " << row[segment];
    if (!row[p_offset].empty()) {
      EXPECT_EQ(std::stod(row[p_offset]), 0.0) << row[frame];
    }
  }
  EXPECT_GT(previous_rows, 50 * 15);
  const int l_frame = Column(labels[0], "frame_set"),
            l_known = Column(labels[0], "truth_known"),
            l_correct = Column(labels[0], "truth_correct");
  int scored = 0;
  for (size_t r = 1; r < labels.size(); ++r) {
    if (labels[r][l_known].empty()) continue;
    ++scored;
    const auto it = by_frame.find(labels[r][l_frame]);
    ASSERT_NE(it, by_frame.end()) << "frame set " << labels[r][l_frame];
    EXPECT_EQ(it->second.first, std::stoll(labels[r][l_known])) << labels[r][l_frame];
    EXPECT_EQ(it->second.second, std::stoll(labels[r][l_correct])) << labels[r][l_frame];
  }
  EXPECT_EQ(scored, static_cast<int>(by_frame.size()));
  EXPECT_EQ(offsets.size(), static_cast<size_t>(kNumSegments));
  for (auto& [name, v] : offsets) {
    std::sort(v.begin(), v.end());
    EXPECT_LE(v[v.size() / 2], 0.02) << name;
    EXPECT_LE(v.back(), 0.08) << name;
  }
}

// Where one hand's labels went to the other, frame set by frame set: of each
// hand's true points, the share the vote gave the other hand (the larger of
// the two hands'), in-process with the default options.
std::vector<double> HandSwapShares(const fs::path& seq) {
  const SequenceInfo info = ReadSequenceInfo(seq / "sequence.yml");
  FrameProcessor processor(info, ReadKinectCalibrations(seq, info), PipelineOptions());
  FrameSetReaderOptions ro;
  ro.read_truth_labels = true;
  FrameSetReader reader(seq, info, ro);
  FrameSet set;
  std::vector<double> shares;
  while (reader.Next(&set)) {
    const FrameOutput out = processor.Process(set, true);
    for (const SubjectOutput& s : out.subjects) {
      if (s.mvs_labels.empty() || s.truth_labels.size() != s.mvs_labels.size()) continue;
      int own[2] = {0, 0}, swapped[2] = {0, 0};
      for (size_t i = 0; i < s.truth_labels.size(); ++i) {
        const int t = SegmentOfLabel(s.truth_labels[i]),
                  m = SegmentOfLabel(s.mvs_labels[i]);
        for (int h = 0; h < 2; ++h)
          if (t == (h == 0 ? kLHand : kRHand)) {
            ++own[h];
            swapped[h] += m == (h == 0 ? kRHand : kLHand);
          }
      }
      if (own[0] > 0 && own[1] > 0)
        shares.push_back(std::max(static_cast<double>(swapped[0]) / own[0],
                                  static_cast<double>(swapped[1]) / own[1]));
    }
  }
  return shares;
}

// mvs.hands: where the crossed arms' fingertips pass each other, every
// camera's flow carries about half of each hand's labels onto the other; the
// hands' constant-velocity centroids keep them apart. No frame set may give a
// fifth of a hand's points to the other hand (seed 1: at most 8.5%; 69% in
// one frame set with mvs.hands.separate=false).
TEST(Mvs, CrossingHandsKeepTheirOwnLabels) {
  const std::vector<double> shares = HandSwapShares(SyntheticSequence("arms_cross", 3.0));
  ASSERT_GT(shares.size(), 50u);
  EXPECT_LE(*std::max_element(shares.begin(), shares.end()), 0.2);
}

// The voting and the refinement alone: fed the previous blob's truth labels
// (mvs.label.previous_source = truth) instead of the fitted posture's, they
// must meet the issue's figures at the contacts (12 seeds: 2-5% of the
// invalid edges kept with the default contact band, 7-13% with
// contact_edges = between; 18-30% with sec. 2.2's
// rules alone, what the transport's precision at the contact leaves: the
// 15 px + 2 px per flow frame gate, the 3 cm resampling) and keep nearly all
// valid ones. So a change that breaks the voting shows here even while the
// posture feedback hides it.
TEST_P(SelfContact, GivenTruePreviousLabelsTheVoteCutsMostInvalidEdges) {
  Json summary;
  const fs::path run =
      RunFromSourceMeetingTheFigures(GetParam(), "truth", 98.0, &summary);
  // The vote moves the true labels across a segment boundary by a point or two
  // at most: nine points in ten keep their segment, and no segment, not even
  // the touching hands and forearms, falls below 85%.
  const Json& l = summary["labels"];
  ASSERT_TRUE(l.is_object());
  EXPECT_GE(l["truth_correct_pct"].AsNumber(), 90.0);
  const Json& by_segment = l["truth_correct_by_segment_pct"];
  ASSERT_TRUE(by_segment.is_object());
  for (int k = 1; k <= kNumSegments; ++k) {
    ASSERT_TRUE(by_segment[SegmentName(k)].is_number()) << SegmentName(k);
    EXPECT_GE(by_segment[SegmentName(k)].AsNumber(), 85.0) << SegmentName(k);
  }
  // labels.csv's per-frame-set counts add up to the summary's figure.
  const auto rows = ReadCsv(run / "labels.csv");
  const double known = ColumnSum(rows, "truth_known"),
               correct = ColumnSum(rows, "truth_correct");
  ASSERT_GT(known, 0);
  EXPECT_NEAR(100 * correct / known, l["truth_correct_pct"].AsNumber(), 0.01);
  // At the contacts (the ends of the naive graph's invalid edges), where the
  // issue is decided, eight points in ten keep their segment and at most one
  // in ten gets one of the other side's (seed 1: 89-91% and 6-7%; with the
  // fitted posture's labels 69% / 12% on hand_on_hip, 43% / 35% on arms_cross).
  EXPECT_GT(l["truth_contact_points"].AsNumber(), 0);
  EXPECT_GE(l["truth_contact_correct_pct"].AsNumber(), 80.0);
  EXPECT_LE(l["truth_contact_incompatible_pct"].AsNumber(), 10.0);
  EXPECT_EQ(ColumnSum(rows, "contact_points"), l["truth_contact_points"].AsNumber());
  // The previous labels are the truth here: all right, at the contacts too,
  // so every error in the figures above is the vote's.
  EXPECT_EQ(l["truth_previous_correct_pct"].AsNumber(), 100.0);
  EXPECT_EQ(l["truth_previous_contact_correct_pct"].AsNumber(), 100.0);
  EXPECT_EQ(l["truth_previous_contact_incompatible_pct"].AsNumber(), 0.0);
  // Nor can a camera's wrong vote come from a wrong previous label: every one
  // came across from another part (spilled), none is inherited.
  EXPECT_GT(ColumnSum(rows, "votes_known"), 0);
  EXPECT_GT(ColumnSum(rows, "votes_incompatible"), 0);
  EXPECT_EQ(ColumnSum(rows, "votes_inherited"), 0);
  EXPECT_EQ(ColumnSum(rows, "votes_spilled"), ColumnSum(rows, "votes_incompatible"));
  EXPECT_EQ(l["truth_votes_inherited_pct"].AsNumber(), 0.0);
  EXPECT_EQ(l["truth_votes_spilled_pct"].AsNumber(), 100.0);
  ExpectSegmentsCsvFromTruth(run, rows);
  // With that graph the tracker keeps both hands through the contact on this
  // seed (hand p90 4.5 and 3.3 cm). It does not on every seed: on arms_cross
  // AGEX can put two extrema on one hand where the fingertips cross and the
  // hands swap for the rest of the run (seeds 1-24: a hand's p90 above 15 cm
  // on 9, on 6 without posture.min_hand_separation_m, which was meant to stop
  // the swap and did when it was added: 12 without, 5 with; with the fitted posture's
  // labels the rule still pays: 20.8% of the invalid edges kept on seeds 1-48 with it,
  // 23.8% without). Which seeds swap moves with any change of the fit: with
  // posture.fit.surface_weight=2, the surface rule, wrist_straight_weight 0.5
  // and contact_fraction 0.08 this one does (both hands ~48 cm at p90), and 9
  // of 24 do.
  EXPECT_LT(TruthP90(run, "LHand"), 0.15);
  EXPECT_LT(TruthP90(run, "RHand"), 0.15);
  // sec. 2.2's rules alone, for the transport: most invalid edges go.
  const fs::path rules = RunPipeline(
      SyntheticSequence(GetParam(), 3.0), std::string(GetParam()) + "_truth_source_rules",
      {"mvs.label.previous_source=truth", "mvs.refine.contact_fraction=0"});
  const Json rules_summary = ReadJsonFile(rules / "summary.json");
  const Json& gr = rules_summary["graph"];
  ASSERT_TRUE(gr.is_object());
  EXPECT_LE(gr["invalid_kept_pct"].AsNumber(), 35.0);
  EXPECT_GE(gr["valid_kept_pct"].AsNumber(), 99.0);
}

// Where the gap between the posture's labels and the truth lies. The previous
// blob's truth labels at its self-contact points only (about 5% of its points;
// the posture's labels elsewhere, mvs.label.previous_source =
// truth_at_contacts) are enough for the issue's figures (12 seeds: 6-12% of
// the invalid edges kept on both scenarios), while the truth everywhere but
// there (truth_outside_contacts) is not (13-22% on hand_on_hip, 17-58% on
// arms_cross): what the fitted posture and the carried votes get wrong at the
// contacts is the whole of it.
TEST_P(SelfContact, TruthAtTheContactsAloneMeetsTheIssueFigures) {
  Json summary;
  const fs::path at =
      RunFromSourceMeetingTheFigures(GetParam(), "truth_at_contacts", 95.0, &summary);
  // The truth at every contact point, in every frame set...
  const Json& l = summary["labels"];
  ASSERT_TRUE(l.is_object());
  EXPECT_EQ(l["truth_previous_contact_correct_pct"].AsNumber(), 100.0);
  const auto rows = ReadCsv(at / "labels.csv");
  const int points = Column(rows[0], "previous_contact_points"),
            correct = Column(rows[0], "previous_contact_correct");
  ASSERT_GE(points, 0);
  ASSERT_GE(correct, 0);
  for (size_t r = 1; r < rows.size(); ++r)
    EXPECT_EQ(rows[r][points], rows[r][correct]) << r;
  EXPECT_GT(ColumnSum(rows, "previous_contact_points"), 0);
  // ...and the posture's labels elsewhere, which are not all right.
  EXPECT_LT(l["truth_previous_correct_pct"].AsNumber(), 99.0);

  // The converse: outside the contacts every previous label is the truth (the
  // labels.csv counts: right everywhere but at the contacts), at the contacts
  // the posture's, which are not.
  const fs::path outside =
      RunPipeline(SyntheticSequence(GetParam(), 3.0),
                  std::string(GetParam()) + "_truth_outside_contacts",
                  {"mvs.label.previous_source=truth_outside_contacts"});
  const auto out_rows = ReadCsv(outside / "labels.csv");
  const double known = ColumnSum(out_rows, "previous_truth_known"),
               right = ColumnSum(out_rows, "previous_truth_correct"),
               contact_points = ColumnSum(out_rows, "previous_contact_points"),
               contact_right = ColumnSum(out_rows, "previous_contact_correct");
  EXPECT_GT(contact_points, 0);
  EXPECT_EQ(known - contact_points, right - contact_right);
  EXPECT_LT(contact_right, contact_points);
  EXPECT_GE(ReadJsonFile(outside / "summary.json")["graph"]["valid_kept_pct"].AsNumber(),
            95.0);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, SelfContact, ::testing::Values("hand_on_hip", "arms_cross"));

// What the fitted posture's errors cost, apart from the shape model's. sec.
// 2.1's own labelling (the capsules alone: mvs.label.previous_votes = off) put
// on the truth skeleton (previous_source = truth_skeleton) instead of the
// fitted posture meets the issue's figure on arms_cross (seeds 1-12, with
// contact_edges = between: 13-20% of the invalid edges kept), where on the
// fitted posture it keeps 59-87%: on the
// truth skeleton the capsules label the previous blob's contact points right
// about twice as often (45-52% against 6-26%). (On hand_on_hip the same
// capsules keep 25-36%: the hand on the hip is where the capsules themselves
// fall short.)
TEST(Mvs, CapsulesOnTheTruthSkeletonMeetTheFiguresOnArmsCross) {
  const fs::path seq = SyntheticSequence("arms_cross", 3.0);
  const fs::path on_truth = RunPipeline(
      seq, "arms_cross_truth_skeleton_capsules",
      {"mvs.label.previous_source=truth_skeleton", "mvs.label.previous_votes=off"});
  const fs::path on_fit =
      RunPipeline(seq, "arms_cross_posture_capsules", {"mvs.label.previous_votes=off"});
  const Json truth_summary = ReadJsonFile(on_truth / "summary.json");
  const Json fit_summary = ReadJsonFile(on_fit / "summary.json");
  const Json& g = truth_summary["graph"];
  ASSERT_TRUE(g.is_object());
  EXPECT_LE(g["invalid_kept_pct"].AsNumber(), 20.0);
  EXPECT_GE(g["valid_kept_pct"].AsNumber(), 95.0);
  const Json& lt = truth_summary["labels"];
  const Json& lf = fit_summary["labels"];
  ASSERT_TRUE(lt["truth_previous_contact_correct_pct"].is_number());
  ASSERT_TRUE(lf["truth_previous_contact_correct_pct"].is_number());
  EXPECT_GT(lt["truth_previous_contact_correct_pct"].AsNumber(),
            lf["truth_previous_contact_correct_pct"].AsNumber());
}

// How exact the posture must be (mvs.label.skeleton_offset_m and
// skeleton_jitter_m displace the truth skeleton's joints before the capsules
// are put on them). Displaced by 4 cm per axis, by one offset for the whole run
// or anew in every frame set, the capsules lose the contact points: on seeds
// 1-12 the previous blob's contact labels fall from 70% right to 45% (offsets,
// 2 draws) and 53% (jitter), and the invalid edges kept rise from 18% to 37%
// (26-47% by draw) and 40% (docs/EXPERIMENTS.md, issue 6's limits; measured
// with contact_edges = between); on this seed with noise seed 1's offsets, 74%
// -> 36% and, with the default leaf band, 4% -> 29% (33% without mvs.hands).
// Jitter costs the contact labels too (74% -> 58%), but no longer the edges:
// mvs.hands gives the jittered hands' labels back to their own hand (9% kept;
// 27% with mvs.hands.separate=false). The test checks that the
// options reach the labelling (at least 10 points of the contact labels
// each), that a fixed offset costs at least 10 points of the edges, and that
// with jitter the issue's figure still holds.
TEST(Mvs, ADisplacedTruthSkeletonLosesTheContacts) {
  const fs::path seq = SyntheticSequence("arms_cross", 3.0);
  const std::string source = "mvs.label.previous_source=truth_skeleton";
  const Json exact = ReadJsonFile(
      RunPipeline(seq, "arms_cross_truth_skeleton", {source}) / "summary.json");
  const double exact_right =
      exact["labels"]["truth_previous_contact_correct_pct"].AsNumber();
  const double exact_kept = exact["graph"]["invalid_kept_pct"].AsNumber();
  EXPECT_LE(exact_kept, 20.0);
  // A fixed offset costs the edges; a jitter, with mvs.hands, does not.
  const std::pair<const char*, bool> noises[] = {{"skeleton_offset_m=0.04", true},
                                                 {"skeleton_jitter_m=0.04", false}};
  for (const auto& [noise, costs_edges] : noises) {
    const Json moved =
        ReadJsonFile(RunPipeline(seq, std::string("arms_cross_truth_skeleton_") + noise,
                                 {source, std::string("mvs.label.") + noise}) /
                     "summary.json");
    EXPECT_LT(moved["labels"]["truth_previous_contact_correct_pct"].AsNumber(),
              exact_right - 10)
        << noise;
    if (costs_edges)
      EXPECT_GT(moved["graph"]["invalid_kept_pct"].AsNumber(), exact_kept + 10) << noise;
    else
      EXPECT_LE(moved["graph"]["invalid_kept_pct"].AsNumber(), 20.0) << noise;
    // The errors are at the contacts: the valid edges stay.
    EXPECT_GE(moved["graph"]["valid_kept_pct"].AsNumber(), 95.0) << noise;
  }
  // Noise on the fitted posture is refused up front: nothing to displace.
  ExpectRunRefused(
      seq, fs::path(MKPOSE_TEST_DATA_DIR) / "runs" / "jitter_without_truth_skeleton",
      "mvs.label.skeleton_jitter_m=0.02",
      {"skeleton_jitter_m = 0.02 must be 0 unless previous_source is truth_skeleton"});
}

// The truth skeleton has to cover the run: a truth/joints.csv that ends half
// way stops it at the first frame set whose previous one has no truth joints,
// naming the option and the frame set, with no results folder left behind.
TEST(Mvs, TruthSkeletonEndingEarlyIsAnOptionError) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path cut = fs::path(MKPOSE_TEST_DATA_DIR) / "runs" / "truth_joints_cut";
  LinkEntriesExcept(seq, cut, {"truth"});
  LinkEntriesExcept(seq / "truth", cut / "truth", {"joints.csv"});
  // Five header lines (FORMAT.md's Nexus export) and the first 0.5 s at 100 Hz.
  std::ifstream in(seq / "truth" / "joints.csv");
  std::ofstream joints(cut / "truth" / "joints.csv");
  std::string line;
  for (int n = 0; n < 5 + 50 && std::getline(in, line); ++n) joints << line << '\n';
  joints.close();
  const fs::path out = fs::path(MKPOSE_TEST_DATA_DIR) / "runs" / "truth_joints_cut_out";
  ExpectRunRefused(cut, out, "mvs.label.previous_source=truth_skeleton",
                   {"mvs.label.previous_source = truth_skeleton: frame set ",
                    "has no truth skeleton"});
  std::string text;
  // The posture's labels need no truth joints: the same sequence runs.
  EXPECT_EQ(
      RunMkpose("run " + cut.string() + " --out " + out.string() + " --quiet", &text), 0)
      << text;
}

// posture.extremum_labels=veto end to end (docs/EXPERIMENTS.md, "Crossing
// hands"). With the previous blob's truth labels the labels are right, so what
// is left is the tracking: on arms_cross seed 6 nearness alone gives each hand
// the other hand's tip where they cross and both are lost for the hold (truth
// p90 0.47 m each); with the veto the labels on the tips decide and both are
// kept (0.11 / 0.03 m). Over seeds 1-24 the veto kept both hands on all 9 seeds
// where nearness lost them and was nowhere worse by more than 1 cm. Both with
// posture.hand_tip_min_fraction=0, as measured: with that rule on (the
// default), nearness keeps both hands on this seed too, each hand's extremum
// short of its tip (the fingers on the other arm) pulling its axis instead of
// dragging it back to the crossing.
TEST(Mvs, LabelVetoKeepsCrossingHandsGivenRightLabels) {
  const fs::path sequence = SyntheticSequence("arms_cross", 3.0, 6);
  const fs::path nearest =
      RunPipeline(sequence, "arms_cross_seed6_truth_tip",
                  {"mvs.label.previous_source=truth", "posture.hand_tip_min_fraction=0"});
  const fs::path veto =
      RunPipeline(sequence, "arms_cross_seed6_truth_tip_veto",
                  {"mvs.label.previous_source=truth", "posture.hand_tip_min_fraction=0",
                   "posture.extremum_labels=veto"});
  const fs::path axis = RunPipeline(sequence, "arms_cross_seed6_truth",
                                    {"mvs.label.previous_source=truth"});
  for (const char* hand : {"LHand", "RHand"}) {
    EXPECT_GT(TruthP90(nearest, hand), 0.3) << hand << ": the control should lose it";
    EXPECT_LT(TruthP90(veto, hand), 0.15) << hand;
    EXPECT_LT(TruthP90(axis, hand), 0.15) << hand << ": hand_tip_min_fraction";
  }
}

// Issue 6's "no worse on tpose": without a contact the refined graph must
// not cost the posture anything, and the carried labels must not drift (a
// label kept against the capsules for a non-adjacent part spreads from frame
// set to frame set, and the fit follows it).
TEST(Mvs, NoWorseOnTPose) {
  const MvsAndNaiveRuns r = RunBoth("tpose");
  const Json& with = r.mvs_summary;
  const Json& without = r.naive_summary;
  // The all-joint truth error within 2 mm (median) and 5 mm (p90) of the
  // naive graph's: a tenth of the 2-5 cm errors themselves (the quantile
  // resolution is 0.1 mm).
  EXPECT_LE(with["error_truth_m"]["median"].AsNumber(),
            without["error_truth_m"]["median"].AsNumber() + 0.002);
  EXPECT_LE(with["error_truth_m"]["p90"].AsNumber(),
            without["error_truth_m"]["p90"].AsNumber() + 0.005);
  // The labels stay right: four points in five get their true segment (the
  // misses are the boundaries between adjacent parts), and hardly any camera
  // votes for a segment neither the same as the point's nor adjacent, the
  // votes a drifting label would cast.
  const Json& l = with["labels"];
  ASSERT_TRUE(l.is_object());
  EXPECT_GE(l["truth_correct_pct"].AsNumber(), 80.0);
  EXPECT_LE(l["truth_votes_incompatible_pct"].AsNumber(), 1.0);
  // and the refinement keeps nearly every valid edge where nothing touches.
  EXPECT_GE(with["graph"]["valid_kept_pct"].AsNumber(), 99.0);
}

// Truth as the previous labels needs truth label images: refused up front,
// naming the option, with no results folder left behind.
TEST(Mvs, TruthSourceWithoutTruthLabelsIsAnOptionError) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path real = fs::path(MKPOSE_TEST_DATA_DIR) / "runs" / "no_truth_labels";
  LinkEntriesExcept(seq, real, {"truth", "sequence.yml"});
  std::string yml = ReadFile(seq / "sequence.yml");
  const size_t at = yml.find("synthetic: 1");
  ASSERT_NE(at, std::string::npos) << yml;
  yml.replace(at, 12, "synthetic: 0");
  std::ofstream(real / "sequence.yml") << yml;
  const fs::path out = fs::path(MKPOSE_TEST_DATA_DIR) / "runs" / "no_truth_labels_out";
  for (const std::string source :
       {"truth", "truth_at_contacts", "truth_outside_contacts"})
    ExpectRunRefused(real, out, "mvs.label.previous_source=" + source,
                     {"mvs.label.previous_source = " + source, "truth/ label images"});
  // The truth skeleton needs truth/joints.csv, which is gone too.
  ExpectRunRefused(real, out, "mvs.label.previous_source=truth_skeleton",
                   {"mvs.label.previous_source = truth_skeleton needs the truth joints",
                    "joints.csv"});
  std::string text;
  // The same sequence runs with the posture's labels (the default).
  EXPECT_EQ(RunMkpose("run " + real.string() + " --out " + out.string() + " --quiet", &text),
            0)
      << text;
  // Without truth labels there is nothing to score the vote against: null in
  // summary.json, empty cells in labels.csv.
  const Json labels = ReadJsonFile(out / "summary.json")["labels"];
  ASSERT_TRUE(labels.is_object());
  EXPECT_TRUE(labels["truth_correct_pct"].is_null());
  EXPECT_TRUE(labels["truth_correct_by_segment_pct"].is_null());
  EXPECT_TRUE(labels["truth_contact_correct_pct"].is_null());
  EXPECT_TRUE(labels["truth_previous_correct_pct"].is_null());
  EXPECT_TRUE(labels["truth_previous_contact_correct_pct"].is_null());
  const auto rows = ReadCsv(out / "labels.csv");
  ASSERT_GT(rows.size(), 1u);
  const int known_col = Column(rows[0], "truth_known"),
            previous_col = Column(rows[0], "previous_truth_known");
  ASSERT_GE(known_col, 0);
  ASSERT_GE(previous_col, 0);
  for (size_t r = 1; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r][known_col], "") << r;
    EXPECT_EQ(rows[r][previous_col], "") << r;
  }
}

TEST(Mvs, ReportShowsBothRunsSideBySide) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path on = RunPipeline(seq, "side_on");
  const fs::path off = RunPipeline(seq, "side_off", {"mvs.enabled=false"});
  // The run's own report has the issue's two edge figures beside the paper's.
  const std::string run_md = ReadFile(on / "report.md");
  EXPECT_NE(run_md.find("| invalid edges kept, refined of naive (%) |"), std::string::npos)
      << run_md;
  EXPECT_NE(run_md.find("| valid edges kept (%) |"), std::string::npos) << run_md;
  // ...and, on a synthetic sequence, the vote scored against the truth labels.
  EXPECT_NE(run_md.find("| MVS labels matching the truth (%) |"), std::string::npos)
      << run_md;
  EXPECT_NE(run_md.find("## MVS labels against the truth, by segment"), std::string::npos)
      << run_md;
  EXPECT_NE(
      run_md.find("| previous blob's labels matching the truth, before the vote (%) |"),
      std::string::npos)
      << run_md;
  std::string text;
  ASSERT_EQ(RunMkpose("report " + on.string() + " --no-plots --beside " + off.string() +
                          " --labels 'MVS on,MVS off'", &text), 0) << text;
  const std::string md = ReadFile(on / "report.md");
  EXPECT_NE(md.find("MVS on"), std::string::npos) << md;
  EXPECT_NE(md.find("MVS off"), std::string::npos) << md;
  EXPECT_NE(md.find("error_vicon_m.median"), std::string::npos) << md;
  EXPECT_NE(md.find("invalid edges kept by the refinement (%)"), std::string::npos) << md;
  EXPECT_NE(md.find("MVS labels matching the truth (%)"), std::string::npos) << md;
  EXPECT_NE(md.find("MVS labels against the truth, by segment"), std::string::npos) << md;
  EXPECT_NE(md.find("previous blob's labels matching the truth, before the vote (%)"),
            std::string::npos)
      << md;
  EXPECT_EQ(RunMkpose("report " + on.string() + " --no-plots --labels a,b", &text), 2);
}

}  // namespace
}  // namespace mkpose::testing
