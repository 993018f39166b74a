// End-to-end: synthetic sequences through the whole pipeline, scored against
// their ground truth (issue 5's and 6's acceptance figures).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "mkpose/eval/json.h"
#include "mkpose/eval/report.h"
#include "mkpose/eval/results_io.h"
#include "mkpose/geometry/body.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/sequence.h"
#include "mkpose/io/vicon.h"
#include "mkpose/pipeline/processor.h"
#include "sequences.h"

namespace mkpose::testing {
namespace {

namespace fs = std::filesystem;

double Figure(const Json& summary, const std::string& block, const std::string& key) {
  const Json& b = summary[block];
  EXPECT_TRUE(b.is_object()) << block << " missing in summary.json";
  const Json& v = b[key];
  EXPECT_TRUE(v.is_number()) << block << "." << key << " is not a number";
  return v.is_number() ? v.AsNumber() : NAN;
}

TEST(Pipeline, TPoseWithinTheIssuesErrorBounds) {
  const fs::path seq = SyntheticSequence("tpose", 3.0);
  const fs::path out = RunPipeline(seq, "tpose_default");
  const Json summary = ReadJsonFile(out / "summary.json");
  // Issue 5: median at most 0.10 m against the (surface) Vicon joints and
  // 0.07 m against the true joint centres (paper: 0.149 m on its T-pose).
  EXPECT_LE(Figure(summary, "error_vicon_m", "median"), 0.10);
  EXPECT_LE(Figure(summary, "error_truth_m", "median"), 0.07);
  // Truth medians of single joints. The Head joint is the head's centre
  // (posture.proportions.head_centre_below_top): within 2.2 cm of the
  // truth's. At the head capsule's axis end, one head radius below the
  // crown, it was 2.6 cm on this sequence. The feet's extrema pull the top
  // front of the toe spheres (posture.fit.toe_angle_deg): the Foot joints
  // within 5 cm (4.1 and 4.3 cm measured), where pulled onto the toe tips
  // (toe_angle_deg=0) they were 5.8 and 5.9 cm off.
  {
    const std::map<std::string, double> bound{
        {"Head", 0.022}, {"LFoot", 0.05}, {"RFoot", 0.05}};
    const auto joints = ReadCsv(out / "joints.csv");
    ASSERT_GT(joints.size(), 1u);
    const int name = Column(joints[0], "joint"),
              med = Column(joints[0], "truth_median_m");
    std::set<std::string> found;
    for (size_t r = 1; r < joints.size(); ++r)
      if (const auto b = bound.find(joints[r][name]); b != bound.end()) {
        EXPECT_LT(std::stod(joints[r][med]), b->second) << b->first;
        EXPECT_TRUE(found.insert(b->first).second) << b->first << " twice";
      }
    EXPECT_EQ(found.size(), bound.size());
  }
  // Every frame set yields a posture or a counted outcome.
  const auto frames = ReadCsv(out / "frames.csv");
  ASSERT_GT(frames.size(), 1u);
  const int status = Column(frames[0], "status");
  const std::set<std::string> known{"no_human", "not_initialised", "initialised",
                                    "tracked",  "fit_failed",      "lost"};
  std::set<std::string> sets_seen;
  for (size_t r = 1; r < frames.size(); ++r) {
    EXPECT_TRUE(known.count(frames[r][status])) << "row " << r << ": " << frames[r][status];
    sets_seen.insert(frames[r][0]);
  }
  const int frame_sets = static_cast<int>(summary["frame_sets"].AsNumber());
  EXPECT_EQ(static_cast<int>(sets_seen.size()), frame_sets);
  EXPECT_GE(summary["frame_sets_with_posture"].AsNumber(), 0.8 * frame_sets);
  EXPECT_EQ(summary["frame_sets_initialisation"].AsNumber(), 1);

  // postures.csv: a row per frame set and subject with a posture (frames.csv's
  // rows with a fit cost), the 20 joints in metres. Scored again against
  // truth/joints.csv at the row's host time, they give frames.csv's truth
  // errors to the printed precision (a joint's columns swapped, or printed in
  // another unit or frame, would not).
  const auto postures = ReadCsv(out / "postures.csv");
  ASSERT_GT(postures.size(), 1u);
  const std::vector<std::string>& ph = postures[0];
  const int fs_col = Column(frames[0], "frame_set"),
            subject = Column(frames[0], "subject"), cost = Column(frames[0], "fit_cost");
  std::map<std::pair<std::string, std::string>, size_t> frame_row;
  for (size_t r = 1; r < frames.size(); ++r)
    if (!frames[r][cost].empty()) frame_row[{frames[r][fs_col], frames[r][subject]}] = r;
  EXPECT_EQ(postures.size() - 1, frame_row.size());
  const SequenceInfo info = ReadSequenceInfo(seq / "sequence.yml");
  SkeletonReader truth(seq / "truth" / "joints.csv", info.subjects,
                       ReadViconCalibration(seq / "calibration" / "vicon.yml"));
  // The columns, looked up once: a joint's x, y, z here and its truth error
  // in frames.csv.
  const int p_set = Column(ph, "frame_set"), p_subject = Column(ph, "subject"),
            p_status = Column(ph, "status"), p_time = Column(ph, "host_time_s");
  ASSERT_TRUE(p_set >= 0 && p_subject >= 0 && p_status >= 0 && p_time >= 0);
  std::array<std::array<int, 3>, kNumJoints> p_xyz;
  std::array<int, kNumJoints> terr_col;
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string name = JointName(j);
    for (int k = 0; k < 3; ++k) {
      p_xyz[j][k] = Column(ph, name + "_" + "xyz"[k]);
      ASSERT_GE(p_xyz[j][k], 0) << name << "_"
                                << "xyz"[k];
    }
    terr_col[j] = Column(frames[0], "terr_" + name);
    ASSERT_GE(terr_col[j], 0) << name;
  }
  int scored = 0;
  for (size_t r = 1; r < postures.size(); ++r) {
    const auto& row = postures[r];
    ASSERT_EQ(row.size(), ph.size()) << "postures.csv row " << r;
    const auto it = frame_row.find({row[p_set], row[p_subject]});
    ASSERT_NE(it, frame_row.end())
        << "postures.csv row " << r << " has no frames.csv row";
    const std::vector<std::string>& frame = frames[it->second];
    EXPECT_EQ(row[p_status], frame[status]);
    const SkeletonSample t = truth.Sample(std::stod(row[p_time]));
    ASSERT_EQ(t.position.size(), 1u);
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector3d p(std::stod(row[p_xyz[j][0]]), std::stod(row[p_xyz[j][1]]),
                              std::stod(row[p_xyz[j][2]]));
      const std::string& terr = frame[terr_col[j]];
      ASSERT_FALSE(terr.empty()) << JointName(j) << " at postures.csv row " << r;
      EXPECT_NEAR((p - t.position[0][j]).norm(), std::stod(terr), 3e-6)
          << JointName(j) << " at postures.csv row " << r;
      ++scored;
    }
  }
  EXPECT_GE(scored, 0.8 * frame_sets * kNumJoints);
}

// landmarks.csv and summary.json's landmarks block score the landmark stage
// against the truth. In the T-pose every landmark is found in nearly every
// frame set, each primary lies on its own limb end, and each ring centres
// within 5 cm of its truth joint (those lie on the body surface: FORMAT.md).
// The table and the block agree, and a ring's distance is given exactly when
// the ring exists (used or gated), a primary's side exactly when it is used.
TEST(Pipeline, LandmarksAreScoredAgainstTheTruth) {
  const fs::path seq = SyntheticSequence("tpose", 3.0);
  const fs::path out = RunPipeline(seq, "tpose_landmarks");
  const Json summary = ReadJsonFile(out / "summary.json");
  const Json& lm = summary["landmarks"];
  ASSERT_TRUE(lm.is_object());
  const auto rows = ReadCsv(out / "landmarks.csv");
  ASSERT_GT(rows.size(), 1u);
  const auto frames = ReadCsv(out / "frames.csv");
  const int status = Column(frames[0], "status");
  size_t subject_rows = 0;
  for (size_t r = 1; r < frames.size(); ++r)
    subject_rows += frames[r][status] != "no_human";
  EXPECT_EQ(rows.size() - 1, subject_rows);
  const char* primaries[] = {"Head", "LHand", "RHand", "LFoot", "RFoot"};
  const char* secondaries[] = {"Neck",   "LWrist", "LElbow", "RWrist", "RElbow",
                               "LAnkle", "LKnee",  "RAnkle", "RKnee"};
  auto check = [&](const std::string& name, bool primary) {
    SCOPED_TRACE(name);
    const Json& e = lm[name];
    ASSERT_TRUE(e.is_object());
    EXPECT_GE(e["used_pct"].AsNumber(), 95.0);
    if (primary)
      EXPECT_GE(e["on_truth_pct"].AsNumber(), 95.0);
    else
      EXPECT_LE(e["truth_m"]["median"].AsNumber(), 0.05);
    const int state = Column(rows[0], name);
    const int extra = Column(rows[0], name + (primary ? "_on_truth" : "_truth_m"));
    ASSERT_GE(state, 0);
    ASSERT_GE(extra, 0);
    int sought = 0, used = 0;
    for (size_t r = 1; r < rows.size(); ++r) {
      const std::string& st = rows[r][state];
      EXPECT_TRUE(st.empty() || st == "used" || st == "gated" || st == "none") << st;
      EXPECT_TRUE(!primary || st != "gated");
      sought += !st.empty();
      used += st == "used";
      const bool has_extra = !rows[r][extra].empty();
      EXPECT_EQ(has_extra, primary ? st == "used" : st == "used" || st == "gated")
          << "row " << r << ": " << st << " with '" << rows[r][extra] << "'";
    }
    EXPECT_EQ(sought, e["sought"].AsNumber());
    EXPECT_NEAR(100.0 * used / sought, e["used_pct"].AsNumber(), 0.01);
  };
  for (const char* p : primaries) check(p, true);
  for (const char* s : secondaries) check(s, false);
  // Whether a used hand's extremum pulled its axis (posture.hand_tip_min_fraction):
  // 0 or 1 exactly where the hand is used, empty elsewhere.
  for (const char* hand : {"LHand", "RHand"}) {
    SCOPED_TRACE(hand);
    const int state = Column(rows[0], hand);
    const int axis = Column(rows[0], std::string(hand) + "_on_axis");
    ASSERT_GE(axis, 0);
    for (size_t r = 1; r < rows.size(); ++r) {
      const std::string& a = rows[r][axis];
      EXPECT_TRUE(a.empty() || a == "0" || a == "1") << a;
      EXPECT_EQ(!a.empty(), rows[r][state] == "used") << "row " << r;
    }
  }
  EXPECT_NE(ReadFile(out / "report.md").find("## Landmarks"), std::string::npos);
  // `mkpose report` reads the same block back: one row per landmark.
  const std::vector<ReportTable> tables = ReportTables(ReadResultsFolder(out));
  const ReportTable* table = nullptr;
  for (const ReportTable& t : tables)
    if (t.title.rfind("Landmarks", 0) == 0) table = &t;
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->rows.size(), 14u);
  EXPECT_EQ(table->rows[7][0], "LElbow");
  char used[32];
  std::snprintf(used, sizeof(used), "%.1f", lm["LElbow"]["used_pct"].AsNumber());
  EXPECT_EQ(table->rows[7][1], used);
  EXPECT_EQ(table->rows[1][2], "-");  // no gate for a primary
}

// Where the forearms cross on the chest (arms_cross) the elbow rings slide onto
// the torso and the other arm; the tracking gate (posture.
// max_arm_secondary_jump_m) drops those and keeps the ones on the elbow:
// the gated rings lie far from the true elbows, the used ones near them.
TEST(Pipeline, LandmarksShowTheGateDroppingSlidElbowRings) {
  const fs::path seq = SyntheticSequence("arms_cross", 3.0);
  const fs::path out = RunPipeline(seq, "arms_cross_landmarks");
  const Json lm = ReadJsonFile(out / "summary.json")["landmarks"];
  for (const char* elbow : {"LElbow", "RElbow"}) {
    SCOPED_TRACE(elbow);
    const Json& e = lm[elbow];
    ASSERT_TRUE(e.is_object());
    EXPECT_GT(e["gated_pct"].AsNumber(), 5.0);
    EXPECT_GT(e["gated_truth_m"]["median"].AsNumber(), 0.15);
    EXPECT_LT(e["truth_m"]["median"].AsNumber(), 0.05);
  }
  // views/landmarks.csv of a frame set whose left elbow ring was gated shows
  // where that ring lay, at one of the blob's points, and not as a target.
  const auto rows = ReadCsv(out / "landmarks.csv");
  const int elbow = Column(rows[0], "LElbow");
  std::string gated_set;
  for (size_t r = 1; r < rows.size() && gated_set.empty(); ++r)
    if (rows[r][elbow] == "gated") gated_set = rows[r][0];
  ASSERT_FALSE(gated_set.empty());
  const fs::path view = fs::path(MKPOSE_TEST_DATA_DIR) / "runs" / "arms_cross_gated_view";
  fs::remove_all(view);
  std::string output;
  ASSERT_EQ(RunMkpose("run " + seq.string() + " --out " + view.string() +
                          " --quiet --set eval.view_frame_set=" + gated_set,
                      &output),
            0)
      << output;
  const auto marks = ReadCsv(view / "views" / "landmarks.csv");
  const auto points = ReadCsv(view / "views" / "points.csv");
  int gated = 0, targets = 0;
  for (size_t r = 1; r < marks.size(); ++r) {
    if (marks[r][2] != "LElbow") continue;
    gated += marks[r][1] == "gated";
    targets += marks[r][1] == "secondary";
    if (marks[r][1] == "gated") {
      const int v = std::stoi(marks[r][3]);
      EXPECT_GE(v, 0);
      EXPECT_LT(v, static_cast<int>(points.size()) - 1);
    }
  }
  EXPECT_EQ(gated, 1);
  EXPECT_EQ(targets, 0);
}

// views/landmarks.csv and votes.csv: what the fit and the vote were given at
// the dumped frame set. In the T-pose every landmark sits on its own body part
// (truth labels of points.csv) and the primary ones are the AGEX extrema.
TEST(Pipeline, ViewsShowTheLandmarksAndTheVotes) {
  const fs::path seq = SyntheticSequence("tpose", 3.0);
  const fs::path out = RunPipeline(seq, "tpose_views");
  const Json frame = ReadJsonFile(out / "views" / "frame.json");
  const auto frames = ReadCsv(out / "frames.csv");
  bool found = false;
  for (size_t r = 1; r < frames.size(); ++r)
    if (frames[r][0] == std::to_string(static_cast<int>(frame["frame_set"].AsNumber()))) {
      found = true;
      EXPECT_NEAR(std::stod(frames[r][Column(frames[0], "time_s")]),
                  frame["time_s"].AsNumber(), 1e-6);
    }
  EXPECT_TRUE(found) << "views/frame.json names a frame set frames.csv does not have";
  std::map<int, int> truth;  // vertex -> truth label
  const auto points = ReadCsv(out / "views" / "points.csv");
  ASSERT_GT(points.size(), 100u);
  const int index = Column(points[0], "index"), label = Column(points[0], "truth_label");
  for (size_t r = 1; r < points.size(); ++r)
    truth[std::stoi(points[r][index])] = std::stoi(points[r][label]);
  // FORMAT.md segments: a landmark's own part or the one its joint joins.
  const std::map<std::string, std::set<int>> parts = {
      {"Head", {1}},        {"LHand", {6}},       {"RHand", {9}},        {"LFoot", {12}},
      {"RFoot", {15}},      {"Neck", {1, 2}},     {"LWrist", {5, 6}},    {"LElbow", {4, 5}},
      {"RWrist", {8, 9}},   {"RElbow", {7, 8}},   {"LAnkle", {11, 12}},  {"LKnee", {10, 11}},
      {"RAnkle", {14, 15}}, {"RKnee", {13, 14}}};
  const auto rows = ReadCsv(out / "views" / "landmarks.csv");
  ASSERT_FALSE(rows.empty());
  const int kind = Column(rows[0], "kind"), name = Column(rows[0], "name"),
            vertex = Column(rows[0], "vertex");
  std::set<int> extrema, primary;
  std::set<std::string> named;
  for (size_t r = 1; r < rows.size(); ++r) {
    const int v = std::stoi(rows[r][vertex]);
    ASSERT_TRUE(truth.count(v)) << "landmark vertex " << v << " is no blob point";
    if (rows[r][kind] == "extremum") {
      extrema.insert(v);
      continue;
    }
    if (rows[r][kind] == "primary") primary.insert(v);
    named.insert(rows[r][name]);
    ASSERT_TRUE(parts.count(rows[r][name])) << rows[r][name];
    EXPECT_TRUE(parts.at(rows[r][name]).count(truth[v]))
        << rows[r][name] << " on a point of segment " << truth[v];
  }
  EXPECT_EQ(extrema.size(), 5u);
  EXPECT_EQ(primary, extrema);
  EXPECT_GE(named.size(), 12u) << "most secondary landmarks are found in a T-pose";

  // views/votes.csv: each Kinect's vote per point. The label the point got is
  // one the cameras voted for, and in the T-pose the votes are right but at
  // the boundaries between adjacent parts (the capsules' radii are median
  // distances, so the labelled previous parts do not end where the truth's do).
  const auto votes = ReadCsv(out / "views" / "votes.csv");
  ASSERT_EQ(votes.size(), points.size());
  ASSERT_EQ(votes[0].size(), 6u) << "subject, index and one column per Kinect";
  const int mvs = Column(points[0], "mvs_label");
  int cast = 0, right = 0, near = 0, voted_points = 0, among = 0;
  for (size_t r = 1; r < votes.size(); ++r) {
    ASSERT_EQ(votes[r][1], points[r][index]);
    const int t = std::stoi(points[r][label]), m = std::stoi(points[r][mvs]);
    bool any = false, has = false;
    for (size_t k = 2; k < votes[r].size(); ++k) {
      const int v = std::stoi(votes[r][k]);
      if (v == 0) continue;
      any = true;
      has = has || v == m;
      ++cast;
      right += v == t;
      near += !EdgeInvalid(v, t);
    }
    voted_points += any;
    among += any && has;
  }
  EXPECT_EQ(among, voted_points) << "a voted point's label is one of its votes";
  EXPECT_GT(voted_points, 0.9 * (votes.size() - 1));
  EXPECT_GE(right, 0.8 * cast) << right << " of " << cast << " camera votes right";
  EXPECT_GE(near, 0.995 * cast) << near << " of " << cast
                                << " camera votes for the part or an adjacent one";
}

// frames.csv without its timing columns.
std::string FramesWithoutTimings(const fs::path& file) {
  std::string out;
  for (const auto& row : ReadCsv(file)) {
    for (size_t i = 0; i < row.size(); ++i) {
      if (i >= row.size() - (kNumStages + 1)) break;  // ms_* and ms_total are last
      out += row[i] + ",";
    }
    out += "\n";
  }
  return out;
}

// summary.json without fps and latency_ms (timings).
std::string SummaryWithoutTimings(const fs::path& file) {
  const Json s = ReadJsonFile(file);
  Json copy = Json::Object();
  for (const auto& [k, v] : s.items())
    if (k != "fps" && k != "latency_ms") copy.Set(k, v);
  return copy.Dump(2);
}

TEST(Pipeline, ByteIdenticalTablesForAnyThreadCountAndRun) {
  const fs::path seq = SyntheticSequence("wave", 3.0);
  const fs::path a = RunPipeline(seq, "det_t1", {}, 1);
  const fs::path b = RunPipeline(seq, "det_t2", {}, 2);
  const fs::path c = RunPipeline(seq, "det_t2_again", {}, 2);
  for (const fs::path& other : {b, c}) {
    for (const char* f : {"joints.csv", "postures.csv", "graph.csv", "labels.csv",
                          "segments.csv", "landmarks.csv"})
      EXPECT_EQ(ReadFile(a / f), ReadFile(other / f)) << f << " differs in " << other;
    EXPECT_EQ(FramesWithoutTimings(a / "frames.csv"), FramesWithoutTimings(other / "frames.csv"));
    EXPECT_EQ(SummaryWithoutTimings(a / "summary.json"),
              SummaryWithoutTimings(other / "summary.json"));
  }
  EXPECT_FALSE(ReadFile(a / "joints.csv").empty());
}

// The stateless stages (voxel grid, clustering) may run on the preparing
// thread (PrepareAhead) or in Finish: every frame set comes out the same,
// whichever does them (here every other frame set ahead).
TEST(Pipeline, PrepareAheadOrFinishGiveTheSameFrameSets) {
  const fs::path seq = SyntheticSequence("wave", 3.0);
  const SequenceInfo info = ReadSequenceInfo(seq / "sequence.yml");
  const std::vector<KinectCalibration> cals = ReadKinectCalibrations(seq, info);
  PipelineOptions options;
  options.threads = 1;
  FrameProcessor plain(info, cals, options), ahead(info, cals, options);
  FrameSetReaderOptions ro;
  ro.read_truth_labels = true;
  FrameSetReader ra(seq, info, ro), rb(seq, info, ro);
  FrameSet sa, sb;
  int frames = 0, with_posture = 0;
  while (ra.Next(&sa)) {
    ASSERT_TRUE(rb.Next(&sb));
    const FrameOutput a = plain.Process(sa, true);
    PreparedFramePtr p = ahead.Prepare(std::move(sb));
    if (frames % 2 == 0) ahead.PrepareAhead(*p);
    const FrameOutput b = ahead.Finish(*p, true);
    ASSERT_EQ(a.cloud_points, b.cloud_points) << "frame set " << frames;
    ASSERT_EQ(a.clusters, b.clusters);
    ASSERT_EQ(a.subjects.size(), b.subjects.size());
    for (size_t s = 0; s < a.subjects.size(); ++s) {
      const SubjectOutput &x = a.subjects[s], &y = b.subjects[s];
      EXPECT_EQ(x.naive_edge_list, y.naive_edge_list) << "frame set " << frames;
      EXPECT_EQ(x.refined_edge_list, y.refined_edge_list) << "frame set " << frames;
      EXPECT_EQ(x.mvs_labels, y.mvs_labels) << "frame set " << frames;
      ASSERT_EQ(x.has_posture, y.has_posture);
      if (!x.has_posture) continue;
      ++with_posture;
      for (int j = 0; j < kNumJoints; ++j)
        EXPECT_EQ(x.joints[j], y.joints[j]) << "frame set " << frames << " joint " << j;
    }
    ++frames;
  }
  EXPECT_GT(frames, 40);
  EXPECT_GT(with_posture, frames / 2);
}

// Runs the processor in-process and counts the frame sets where the model's
// left and right hands (or feet) are nearer the other side's true joints.
struct SwapCount {
  int tracked = 0;
  int hand_swaps = 0;
  int foot_swaps = 0;
};

SwapCount CountLeftRightSwaps(const fs::path& seq) {
  const SequenceInfo info = ReadSequenceInfo(seq / "sequence.yml");
  const std::vector<KinectCalibration> cals = ReadKinectCalibrations(seq, info);
  const ViconCalibration vc = ReadViconCalibration(seq / "calibration" / "vicon.yml");
  SkeletonReader truth(seq / "truth" / "joints.csv", info.subjects, vc);
  PipelineOptions options;
  options.threads = 2;
  FrameProcessor processor(info, cals, options);
  FrameSetReaderOptions ro;
  FrameSetReader reader(seq, info, ro);
  FrameSet set;
  SwapCount count;
  auto swapped = [](const auto& m, const auto& t, int l, int r) {
    const double same = (m[l] - t[l]).norm() + (m[r] - t[r]).norm();
    const double swap = (m[l] - t[r]).norm() + (m[r] - t[l]).norm();
    return swap < same;
  };
  while (reader.Next(&set)) {
    const FrameOutput out = processor.Process(set);
    const SkeletonSample t = truth.Sample(out.host_time);
    for (const SubjectOutput& s : out.subjects) {
      if (s.status != "tracked") continue;
      ++count.tracked;
      count.hand_swaps += swapped(s.joints, t.position[0], kJLHand, kJRHand);
      count.foot_swaps += swapped(s.joints, t.position[0], kJLFoot, kJRFoot);
    }
  }
  return count;
}

class LeftRight : public ::testing::TestWithParam<const char*> {};

TEST_P(LeftRight, HandsAndFeetKeepTheirSides) {
  const SwapCount c = CountLeftRightSwaps(SyntheticSequence(GetParam(), 3.0));
  ASSERT_GT(c.tracked, 50);
  // Issue 5: the hands and feet keep their left/right labels.
  EXPECT_EQ(c.hand_swaps, 0) << "of " << c.tracked << " tracked frame sets";
  EXPECT_EQ(c.foot_swaps, 0) << "of " << c.tracked << " tracked frame sets";
}

INSTANTIATE_TEST_SUITE_P(Scenarios, LeftRight, ::testing::Values("wave", "turn"));

}  // namespace
}  // namespace mkpose::testing

namespace mkpose::testing {
namespace {

// The sequence cache of these tests is keyed by name; a sequence made by
// another version of the generator is made again (its fingerprint differs),
// one made by this version is reused. (Its own name: no other test uses it.)
TEST(TestSequences, CacheMadeByAnotherGeneratorIsMadeAgain) {
  namespace fs = std::filesystem;
  const fs::path dir = SyntheticSequence("tpose", 0.34);
  const fs::path stamp = dir.parent_path() / (dir.filename().string() + ".generator");
  ASSERT_TRUE(fs::exists(stamp));
  const std::string fingerprint = ReadFile(stamp);
  // Reused while the fingerprint matches: a file planted in it stays.
  std::ofstream(dir / "planted") << "x";
  EXPECT_EQ(SyntheticSequence("tpose", 0.34), dir);
  EXPECT_TRUE(fs::exists(dir / "planted"));
  // Another generator's stamp: made again from scratch.
  std::ofstream(stamp, std::ios::trunc) << "another generator";
  EXPECT_EQ(SyntheticSequence("tpose", 0.34), dir);
  EXPECT_FALSE(fs::exists(dir / "planted"));
  EXPECT_TRUE(fs::exists(dir / "sequence.yml"));
  EXPECT_EQ(ReadFile(stamp), fingerprint);
}

// A one-off sequence is a whole, readable sequence while in scope, outside the
// cache, and gone from the disk once out of scope.
TEST(TestSequences, TemporarySequenceIsRemovedOutOfScope) {
  namespace fs = std::filesystem;
  fs::path dir;
  {
    const TemporarySequence sequence("tpose", 0.2, 3);
    dir = sequence.path();
    EXPECT_EQ(ReadSequenceInfo(dir / "sequence.yml").kinects, 4);
    EXPECT_NE(dir.parent_path().parent_path(),
              fs::path(MKPOSE_TEST_DATA_DIR) / "sequences");
  }
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace mkpose::testing
