// The mkpose command's run path as a user meets it: errors name the file or
// option, exit 1, and leave no results folder behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>

#include "sequences.h"

namespace mkpose::testing {
namespace {

namespace fs = std::filesystem;

fs::path Scratch(const std::string& name) {
  const fs::path p = fs::path(MKPOSE_TEST_DATA_DIR) / "cli" / name;
  fs::remove_all(p);
  fs::remove_all(p.string() + ".partial");
  fs::create_directories(p.parent_path());
  return p;
}

TEST(RunCli, MissingSequenceNamesItAndWritesNothing) {
  const fs::path out = Scratch("missing");
  std::string text;
  EXPECT_EQ(RunMkpose("run /nonexistent/seq --out " + out.string() + " --quiet", &text), 1);
  EXPECT_NE(text.find("/nonexistent/seq"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

TEST(RunCli, UnknownOptionListsValidOnes) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("unknown_option");
  std::string text;
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() +
                          " --quiet --set mvs.serach_radius_px=3", &text), 1);
  EXPECT_NE(text.find("unknown option 'mvs.serach_radius_px'"), std::string::npos) << text;
  EXPECT_NE(text.find("mvs.search_radius_px"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
}

TEST(RunCli, InvalidValueNamesFieldValueAndConstraint) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("invalid_value");
  std::string text;
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() +
                          " --quiet --set cloud.voxel.leaf_size_m=-0.01", &text), 1);
  EXPECT_NE(text.find("leaf_size_m = -0.01"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() + " --threads 0", &text), 1);
  EXPECT_NE(text.find("--threads"), std::string::npos) << text;
}

TEST(RunCli, UsageErrorsExitTwo) {
  std::string text;
  EXPECT_EQ(RunMkpose("run", &text), 2);
  EXPECT_EQ(RunMkpose("run a b --out x", &text), 2);
  EXPECT_EQ(RunMkpose("run a --out x --frobnicate", &text), 2);
  EXPECT_EQ(RunMkpose("nosuchcommand", &text), 2);
  EXPECT_EQ(RunMkpose("run --help", &text), 0);
  EXPECT_NE(text.find("--set key=value"), std::string::npos);
}

TEST(RunCli, RefusesToOverwriteWithoutAsking) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("existing");
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "mine";
  std::string text;
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet", &text), 1);
  EXPECT_NE(text.find("not empty"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
}

// A disk that refuses the views/ dump (a 100 kB file size limit, under which
// the tables stay): the run exits 1 naming the file and leaves no results
// folder, where it used to finish with truncated edge lists and no images.
// mkpose ignores SIGXFSZ itself, so write(2) fails with EFBIG as on a full
// disk instead of the kernel killing it and leaving DIR.partial/ behind.
TEST(RunCli, AFileTheDiskRefusesIsAnErrorNamingIt) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("file_size_limit");
  const std::string cmd = "bash -c \"ulimit -f 100; exec " + std::string(MKPOSE_BINARY) +
                          " run " + seq.string() + " --out " + out.string() +
                          " --quiet --threads 1\" 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) text.append(buf, n);
  const int status = pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_EQ(WEXITSTATUS(status), 1) << text;
  EXPECT_NE(text.find("/views/"), std::string::npos) << text;
  EXPECT_NE(text.find("write failed"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

// --overwrite replaces a results folder and nothing else: not a folder of
// the user's files, not the sequence, not a folder holding the sequence.
TEST(RunCli, OverwriteReplacesOnlyAResultsFolder) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const std::string quick = " --quiet --threads 1 --set eval.max_frame_sets=3";
  std::string text;

  const fs::path mine = Scratch("overwrite_mine");
  fs::create_directories(mine);
  std::ofstream(mine / "keep.txt") << "mine";
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + mine.string() + " --overwrite" +
                          quick,
                      &text),
            1);
  EXPECT_NE(text.find("is not a results folder"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(mine / "keep.txt"));

  EXPECT_EQ(
      RunMkpose("run " + seq.string() + " --out " + seq.string() + " --overwrite" + quick,
                &text),
      1);
  EXPECT_NE(text.find("contains the sequence"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(seq / "sequence.yml"));
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + seq.parent_path().string() +
                          " --overwrite" + quick,
                      &text),
            1);
  EXPECT_NE(text.find("contains the sequence"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(seq / "sequence.yml"));

  const fs::path results = Scratch("overwrite_results");
  ASSERT_EQ(
      RunMkpose("run " + seq.string() + " --out " + results.string() + quick, &text), 0)
      << text;
  EXPECT_EQ(
      RunMkpose("run " + seq.string() + " --out " + results.string() + quick, &text), 1);
  EXPECT_EQ(RunMkpose("run " + seq.string() + " --out " + results.string() +
                          " --overwrite" + quick,
                      &text),
            0)
      << text;
  EXPECT_TRUE(fs::exists(results / "summary.json"));
}

// A hard-linked copy of `from` whose files the test replaces (never edits
// in place, which would change the cached sequence too).
fs::path LinkedCopy(const fs::path& from, const std::string& name) {
  const fs::path to = Scratch(name);
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::create_hard_links);
  return to;
}

// What mkpose info refuses, run refuses too, naming the file, instead of
// running without the Vicon, the truth or a Kinect.
TEST(RunCli, RefusesWhatInfoRefuses) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  struct Case {
    const char* name;
    const char* file;  // relative to the sequence: removed, or replaced by `text`
    bool replace;
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"no_vicon", "vicon/skeleton.csv", false, "", "skeleton.csv: file not found"},
      {"no_truth", "truth/joints.csv", false, "", "joints.csv: file not found"},
      {"no_depth", "kinect1/INDEX.txt", true, "", "INDEX.txt: has no depth frames"},
  };
  for (const Case& c : cases) {
    const fs::path copy = LinkedCopy(seq, std::string("refuse_") + c.name);
    fs::remove(copy / c.file);
    if (c.replace) std::ofstream(copy / c.file) << c.text;
    const fs::path out = Scratch(std::string("refuse_") + c.name + "_run");
    std::string text;
    EXPECT_EQ(RunMkpose("info " + copy.string(), &text), 1) << c.name << ": " << text;
    EXPECT_EQ(
        RunMkpose("run " + copy.string() + " --out " + out.string() + " --quiet", &text),
        1)
        << c.name << ": " << text;
    EXPECT_NE(text.find(c.message), std::string::npos) << c.name << ": " << text;
    EXPECT_FALSE(fs::exists(out)) << c.name;
    EXPECT_FALSE(fs::exists(out.string() + ".partial")) << c.name;
    fs::remove_all(copy);
  }
}

// SIGTERM (or Ctrl-C) in the middle of a run or a sweep: exit 128 + the
// signal, and nothing half-written left (no DIR, no DIR.partial/, no point's).
TEST(RunCli, AnInterruptedRunOrSweepLeavesNothing) {
  const fs::path seq = SyntheticSequence("tpose", 3.0);
  const fs::path out = Scratch("interrupted");
  const std::string bin = MKPOSE_BINARY;
  // Started in the background, the signal sent once the run has begun.
  auto interrupt = [&](const std::string& args, const fs::path& wait_for) {
    const std::string script = bin + " " + args + " >/dev/null 2>&1 & pid=$!; i=0; " +
                               "while [ ! -e " + wait_for.string() +
                               " ] && [ $i -lt 600 ]; do sleep 0.05; i=$((i+1)); done; " +
                               "sleep 0.3; kill -TERM $pid; wait $pid; echo rc=$?";
    std::string text;
    FILE* pipe = popen(("bash -c '" + script + "'").c_str(), "r");
    char buf[256];
    size_t n;
    while (pipe && (n = fread(buf, 1, sizeof(buf), pipe)) > 0) text.append(buf, n);
    if (pipe) pclose(pipe);
    return text;
  };
  EXPECT_NE(
      interrupt("run " + seq.string() + " --out " + out.string() + " --quiet --threads 2",
                out.string() + ".partial")
          .find("rc=143"),
      std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));

  const fs::path sweep = Scratch("interrupted_sweep");
  EXPECT_NE(
      interrupt("sweep " + seq.string() + " --grid mvs.search_radius_px=15,10,20,25 " +
                    "--jobs 1 --out " + sweep.string() + " --quiet",
                sweep / "points" / "0000.partial")
          .find("rc=143"),
      std::string::npos);
  std::vector<std::string> left;
  if (fs::exists(sweep / "points"))
    for (const auto& e : fs::directory_iterator(sweep / "points"))
      if (e.path().extension() == ".partial") left.push_back(e.path().string());
  EXPECT_TRUE(left.empty()) << left.front();
}

// "--out dir/" (a shell's completion adds the slash) names dir: DIR.partial
// is its sibling, and the finished folder is dir itself.
TEST(RunCli, OutWithATrailingSlashNamesTheFolder) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("trailing_slash");
  std::string text;
  ASSERT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() +
                          "/ --quiet --threads 1 --set eval.max_frame_sets=3",
                      &text),
            0)
      << text;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / ".partial"));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

// A sweep checks every point's options before it makes its folder or starts
// a run, and a --best figure no point has is an error, not exit 0.
TEST(SweepCli, BadPointsAndAnUnknownBestAreErrors) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("sweep_checks");
  const std::string base =
      "sweep " + seq.string() + " --jobs 1 --quiet --out " + out.string();
  std::string text;
  EXPECT_EQ(RunMkpose(base + " --grid no.such.key=1,2", &text), 1);
  EXPECT_NE(text.find("grid point 0000 (no.such.key=1): unknown option 'no.such.key'"),
            std::string::npos)
      << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunMkpose(base + " --grid cloud.voxel.leaf_size_m=0.03,-1", &text), 1);
  EXPECT_NE(text.find("grid point 0001 (cloud.voxel.leaf_size_m=-1): invalid option: "
                      "cloud.voxel.leaf_size_m = -1 must be >= 1e-4"),
            std::string::npos)
      << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(
      RunMkpose(base + " --grid cloud.voxel.leaf_size_m=0.03 --set eval.max_frame_sets=2 "
                       "--best no.such.figure:min",
                &text),
      1);
  EXPECT_NE(text.find("--best no.such.figure:min: no point has this figure"),
            std::string::npos)
      << text;
  EXPECT_TRUE(fs::exists(out / "sweep.csv"));  // the tables are written all the same
}

TEST(RunCli, WritesACompleteResultsFolder) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("complete");
  std::string text;
  ASSERT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet --threads 1", &text), 0) << text;
  for (const char* f :
       {"config.yml", "joints.csv", "frames.csv", "postures.csv", "latency.csv",
        "graph.csv", "labels.csv", "segments.csv", "summary.json", "report.md"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NE(text.find("All"), std::string::npos) << text;  // the per-joint table
  const std::string config = ReadFile(out / "config.yml");
  EXPECT_NE(config.find("mvs.search_radius_px: 15"), std::string::npos) << config;
  EXPECT_NE(config.find("threads: 1"), std::string::npos);
}

TEST(RunCli, UntilStopsAfterTheStage) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  const fs::path out = Scratch("until_decode");
  std::string text;
  ASSERT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() + " --quiet --until decode", &text), 0) << text;
  const auto rows = ReadCsv(out / "frames.csv");
  const int fg = Column(rows[0], "foreground_points"), status = Column(rows[0], "status");
  for (size_t r = 1; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r][fg], "0");
    EXPECT_EQ(rows[r][status], "no_human");
  }
}

// Each later stop point: the stages before it ran (their counts are there, in
// every frame set past the background's start-up), the ones after did not.
// --threads 2 so the stages run ahead on the preparing thread are covered.
TEST(RunCli, UntilVoxelClusterBlobs) {
  const fs::path seq = SyntheticSequence("tpose", 1.0);
  struct Stop {
    const char* stage;
    bool cloud, clusters, humans;
  };
  for (const Stop& stop : {Stop{"voxel", true, false, false}, Stop{"cluster", true, true, false},
                           Stop{"blobs", true, true, true}}) {
    const fs::path out = Scratch(std::string("until_") + stop.stage);
    std::string text;
    ASSERT_EQ(RunMkpose("run " + seq.string() + " --out " + out.string() +
                            " --quiet --threads 2 --until " + stop.stage,
                        &text),
              0)
        << text;
    const auto rows = ReadCsv(out / "frames.csv");
    ASSERT_GT(rows.size(), 20u);
    const int cloud = Column(rows[0], "cloud_points"), clusters = Column(rows[0], "clusters"),
              humans = Column(rows[0], "humans"), joints = Column(rows[0], "err_Head");
    int with_cloud = 0, with_clusters = 0, with_humans = 0;
    for (size_t r = 1; r < rows.size(); ++r) {
      with_cloud += rows[r][cloud] != "0";
      with_clusters += rows[r][clusters] != "0";
      with_humans += rows[r][humans] != "0";
      EXPECT_EQ(rows[r][joints], "") << stop.stage << " row " << r;  // no posture
    }
    const int n = static_cast<int>(rows.size()) - 1;
    EXPECT_EQ(with_cloud > n / 2, stop.cloud) << stop.stage;
    EXPECT_EQ(with_clusters > n / 2, stop.clusters) << stop.stage;
    EXPECT_EQ(with_humans > n / 2, stop.humans) << stop.stage;
    if (!stop.clusters) {
      EXPECT_EQ(with_clusters, 0) << stop.stage;
    }
    if (!stop.humans) {
      EXPECT_EQ(with_humans, 0) << stop.stage;
    }
  }
}

}  // namespace
}  // namespace mkpose::testing
