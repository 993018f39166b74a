#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "mkpose/eval/json.h"
#include "mkpose/geometry/body.h"
#include "results_fixture.h"

namespace fs = std::filesystem;

namespace mkpose {
namespace testing {

namespace {

std::string F6(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  return buf;
}

void WriteText(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

const char* kStages[] = {"decode", "background", "foreground", "voxel",     "cluster",
                         "blobs",  "graph",      "agex",       "landmarks", "fit",
                         "label",  "flow",       "vote",       "refine"};
const double kStageMs[] = {20, 10, 30, 15, 40, 161.8, 50, 30, 20, 100, 111.9, 80, 20, 10};

// A T-pose stick figure (world metres): joint positions of FORMAT.md's list.
void TPoseJoint(int j, double* x, double* y, double* z) {
  static const double p[20][3] = {
      {0, 0, 1.70},     {0, 0, 1.50},     {0, 0, 1.30},     {0, 0, 1.00},
      {-0.20, 0, 1.45}, {-0.45, 0, 1.45}, {-0.65, 0, 1.45}, {-0.75, 0, 1.45},
      {0.20, 0, 1.45},  {0.45, 0, 1.45},  {0.65, 0, 1.45},  {0.75, 0, 1.45},
      {-0.10, 0, 0.95}, {-0.12, 0, 0.50}, {-0.12, 0, 0.08}, {-0.12, 0.1, 0.02},
      {0.10, 0, 0.95},  {0.12, 0, 0.50},  {0.12, 0, 0.08},  {0.12, 0.1, 0.02}};
  *x = p[j][0];
  *y = p[j][1];
  *z = p[j][2];
}

uint32_t Crc32(const std::string& data) {
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

void Be32(std::string* s, uint32_t v) {
  for (int i = 3; i >= 0; --i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

void Chunk(std::string* png, const char* type, const std::string& data) {
  Be32(png, static_cast<uint32_t>(data.size()));
  std::string td = std::string(type, 4) + data;
  *png += td;
  Be32(png, Crc32(td));
}

// A valid RGB PNG with stored (uncompressed) deflate blocks: no zlib needed.
void WritePng(const fs::path& file, int w, int h) {
  std::string raw;
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);  // filter: none
    for (int x = 0; x < w; ++x) {
      raw.push_back(static_cast<char>(40 + x % 64));
      raw.push_back(static_cast<char>(60 + y % 64));
      raw.push_back(static_cast<char>(90));
    }
  }
  std::string z = "\x78\x01";
  for (size_t pos = 0; pos < raw.size() || pos == 0;) {
    size_t n = std::min<size_t>(65535, raw.size() - pos);
    bool last = pos + n >= raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<char>(n & 0xFF));
    z.push_back(static_cast<char>(n >> 8));
    z.push_back(static_cast<char>(~n & 0xFF));
    z.push_back(static_cast<char>((~n >> 8) & 0xFF));
    z += raw.substr(pos, n);
    pos += n;
    if (last) break;
  }
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  Be32(&z, (b << 16) | a);
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  Be32(&ihdr, static_cast<uint32_t>(w));
  Be32(&ihdr, static_cast<uint32_t>(h));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);
  Chunk(&png, "IHDR", ihdr);
  Chunk(&png, "IDAT", z);
  Chunk(&png, "IEND", "");
  WriteText(file, png);
}

void WriteViews(const fs::path& views, const FixtureSpec& spec) {
  fs::create_directories(views);
  std::ostringstream points, naive, refined, skel, overlay;
  points << "subject,index,x,y,z,truth_label,mvs_label\n";
  naive << "subject,i,j,invalid\n";
  refined << "subject,i,j,invalid\n";
  skel << "subject,joint,x,y,z,vicon_x,vicon_y,vicon_z\n";
  overlay << "subject,joint,u,v,vicon_u,vicon_v\n";
  for (size_t s = 0; s < spec.subjects.size(); ++s) {
    const std::string& name = spec.subjects[s];
    // Points along a vertical torso (segment 2) and a left arm (segment 4)
    // bent down next to it: edges between them are the invalid ones (self-contact).
    int index = 0;
    for (int k = 0; k < 10; ++k, ++index)
      points << name << ',' << index << ',' << F6(0.0) << ',' << F6(0.0) << ','
             << F6(1.0 + 0.05 * k) << ',' << LabelOf(static_cast<int>(s) + 1, kTorso)
             << ',' << LabelOf(static_cast<int>(s) + 1, kTorso) << '\n';
    for (int k = 0; k < 10; ++k, ++index)
      points << name << ',' << index << ',' << F6(-0.06) << ',' << F6(0.0) << ','
             << F6(1.0 + 0.05 * k) << ',' << LabelOf(static_cast<int>(s) + 1, kLForearm)
             << ',' << LabelOf(static_cast<int>(s) + 1, kLForearm) << '\n';
    for (int k = 0; k + 1 < 10; ++k) {
      naive << name << ',' << k << ',' << k + 1 << ",0\n";
      naive << name << ',' << 10 + k << ',' << 11 + k << ",0\n";
      refined << name << ',' << k << ',' << k + 1 << ",0\n";
      refined << name << ',' << 10 + k << ',' << 11 + k << ",0\n";
    }
    for (int k = 0; k < 10; ++k) naive << name << ',' << k << ',' << 10 + k << ",1\n";
    refined << name << ",4,14,1\n";  // one invalid edge survives the refinement
    for (int j = 0; j < kNumJoints; ++j) {
      double x, y, z;
      TPoseJoint(j, &x, &y, &z);
      skel << name << ',' << JointName(j) << ',' << F6(x) << ',' << F6(y) << ',' << F6(z)
           << ',' << F6(x + 0.02) << ',' << F6(y) << ',' << F6(z - 0.02) << '\n';
      overlay << name << ',' << JointName(j) << ',' << F6(80 + 60 * x) << ','
              << F6(110 - 55 * z) << ',' << F6(81 + 60 * x) << ',' << F6(111 - 55 * z)
              << '\n';
    }
  }
  WriteText(views / "points.csv", points.str());
  WriteText(views / "naive_edges.csv", naive.str());
  WriteText(views / "refined_edges.csv", refined.str());
  WriteText(views / "skeleton.csv", skel.str());
  WriteText(views / "overlay_k0.csv", overlay.str());
  WritePng(views / "color_k0.png", 160, 120);
  WriteText(views / "frame.json", "{\"frame_set\": 10, \"time_s\": 0.333333}\n");
}

Json Stats(double median, double p90) {
  Json j = Json::Object();
  j.Set("median", Json::Fixed(median, 6));
  j.Set("mean", Json::Fixed(median + 0.002, 6));
  j.Set("std", Json::Fixed(0.082, 6));
  j.Set("p90", Json::Fixed(p90, 6));
  return j;
}

}  // namespace

fs::path ScratchDir(const std::string& name) {
  fs::path dir = fs::path(MKPOSE_TEST_DATA_DIR) / "eval" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteFixtureResults(const fs::path& dir, const FixtureSpec& spec) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  // config.yml
  {
    std::ostringstream c;
    c << "mkpose_version: 0.1.0\nsequence: " << spec.sequence
      << "\nsequence_name: " << spec.sequence_name
      << "\nthreads: 2\nuntil: all\noptions:\n";
    for (const auto& kv : spec.options)
      c << "  " << kv.first << ": " << kv.second << '\n';
    WriteText(dir / "config.yml", c.str());
  }
  // joints.csv
  {
    std::ostringstream s;
    s << "subject,joint,median_m,mean_m,std_m,p90_m,frames,truth_median_m,truth_mean_m,"
         "truth_std_m,truth_p90_m,truth_frames\n";
    for (size_t si = 0; si < spec.subjects.size(); ++si) {
      for (int j = 0; j <= kNumJoints; ++j) {
        double m = spec.base_error_m + 0.01 * si + (j < kNumJoints ? 0.001 * j : 0.0);
        s << spec.subjects[si] << ',' << (j < kNumJoints ? JointName(j) : "All") << ','
          << F6(m) << ',' << F6(m + 0.002) << ',' << F6(0.012) << ','
          << F6(m + spec.p90_extra_m) << ','
          << spec.frame_sets_with_posture * (j < kNumJoints ? 1 : kNumJoints) << ',';
        if (spec.truth) {
          s << F6(m / 2) << ',' << F6(m / 2 + 0.001) << ',' << F6(0.006) << ','
            << F6(m / 2 + 0.01) << ','
            << spec.frame_sets_with_posture * (j < kNumJoints ? 1 : kNumJoints) << '\n';
        } else {
          s << ",,,,\n";
        }
      }
    }
    WriteText(dir / "joints.csv", s.str());
  }
  // frames.csv
  {
    std::ostringstream s;
    s << "frame_set,time_s,time_spread_s,views,foreground_points,cloud_points,clusters,"
         "humans,subject,track,status,blob_points,fit_iterations,fit_cost";
    for (int j = 0; j < kNumJoints; ++j) s << ",err_" << JointName(j);
    for (int j = 0; j < kNumJoints; ++j) s << ",terr_" << JointName(j);
    s << ",naive_edges,refined_edges";
    for (const char* st : kStages) s << ",ms_" << st;
    s << ",ms_total\n";
    for (int f = 0; f < spec.frame_sets; ++f) {
      for (size_t si = 0; si < spec.subjects.size(); ++si) {
        const bool posture = f < spec.frame_sets_with_posture + 1 && f > 0;
        const char* status = f == 0 ? "initialised" : (posture ? "tracked" : "lost");
        s << f << ',' << F6(f / 30.0) << ',' << F6(0.002) << ",4,20000,3000,1,1,"
          << spec.subjects[si] << ",1," << status << ",800,12," << F6(1.5);
        for (int j = 0; j < kNumJoints; ++j) {
          double e = spec.base_error_m + 0.001 * j + 0.002 * (f % 5);
          s << ',' << (posture ? F6(e) : "");
        }
        for (int j = 0; j < kNumJoints; ++j) {
          double e = spec.base_error_m / 2 + 0.001 * j;
          s << ',' << (posture && spec.truth ? F6(e) : "");
        }
        s << ',' << (spec.mvs ? "5000" : "5000") << ',' << (spec.mvs ? "3800" : "");
        double total = 0;
        for (int k = 0; k < 14; ++k) {
          double ms = kStageMs[k] * (1.0 + 0.1 * (f % 3));
          total += ms;
          s << ',' << F6(ms);
        }
        s << ',' << F6(total) << '\n';
      }
    }
    WriteText(dir / "frames.csv", s.str());
  }
  // latency.csv
  {
    std::ostringstream s;
    s << "stage,median_ms,p90_ms,max_ms,cumulative_median_ms\n";
    double cumulative = 0;
    for (int k = 0; k < 14; ++k) {
      cumulative += kStageMs[k];
      s << kStages[k] << ',' << F6(kStageMs[k]) << ',' << F6(kStageMs[k] * 1.2) << ','
        << F6(kStageMs[k] * 1.3) << ',' << F6(cumulative) << '\n';
    }
    s << "total," << F6(cumulative) << ',' << F6(cumulative * 1.2) << ','
      << F6(cumulative * 1.3) << ',' << F6(cumulative) << '\n';
    WriteText(dir / "latency.csv", s.str());
  }
  if (spec.mvs) {
    std::ostringstream g, l;
    g << "frame_set,subject,naive_edges,refined_edges,rejected_a,rejected_b,rejected_c,"
         "contact_removed,invalid_naive,invalid_refined,valid_naive,valid_refined\n";
    l << "frame_set,subject,points,unambiguous,tie,fallback_3d,unlabelled\n";
    for (int f = 1; f <= spec.frame_sets_with_posture; ++f) {
      for (const std::string& subject : spec.subjects) {
        g << f << ',' << subject << ",5000,3800,700,300,200,50,500,114,4500,3686\n";
        l << f << ',' << subject << ",800,488,104,160,48\n";
      }
    }
    WriteText(dir / "graph.csv", g.str());
    WriteText(dir / "labels.csv", l.str());
  }
  if (spec.views) WriteViews(dir / "views", spec);
  // summary.json, last (docs/RESULTS.md)
  Json s = Json::Object();
  s.Set("mkpose_version", "0.1.0");
  s.Set("sequence", spec.sequence_name);
  s.Set("kind", "raw");
  s.Set("frame_sets", spec.frame_sets);
  s.Set("frame_sets_with_posture", spec.frame_sets_with_posture);
  s.Set("frame_sets_no_human", 0);
  s.Set("frame_sets_not_initialised", 0);
  s.Set("frame_sets_initialisation", 1);
  s.Set("frame_sets_fit_failed", 0);
  s.Set("frame_sets_lost", spec.frame_sets_lost);
  s.Set("error_vicon_m", Stats(spec.base_error_m, spec.base_error_m + spec.p90_extra_m));
  s.Set("error_truth_m",
        spec.truth ? Stats(spec.base_error_m / 2, spec.base_error_m / 2 + 0.01) : Json());
  Json& pj = s.Set("per_joint_vicon_m", Json::Object());
  for (int j = 0; j < kNumJoints; ++j) {
    Json e = Json::Object();
    e.Set("median", Json::Fixed(spec.base_error_m + 0.001 * j, 6));
    e.Set("mean", Json::Fixed(spec.base_error_m + 0.001 * j + 0.002, 6));
    e.Set("n", spec.frame_sets_with_posture);
    pj.Set(JointName(j), e);
  }
  Json& subjects = s.Set("subjects", Json::Object());
  for (size_t si = 0; si < spec.subjects.size(); ++si) {
    Json e = Json::Object();
    e.Set("error_vicon_m", Stats(spec.base_error_m + 0.01 * si,
                                 spec.base_error_m + 0.01 * si + spec.p90_extra_m));
    e.Set("frame_sets_with_posture", spec.frame_sets_with_posture);
    subjects.Set(spec.subjects[si], e);
  }
  s.Set("fps", Json::Fixed(spec.fps, 6));
  Json lat = Json::Object();
  lat.Set("median", Json::Fixed(spec.latency_median_ms, 6));
  lat.Set("p90", Json::Fixed(spec.latency_median_ms * 1.2, 6));
  s.Set("latency_ms", lat);
  s.Set("mvs_enabled", spec.mvs);
  s.Set("mvs_available", true);
  if (spec.mvs) {
    Json g = Json::Object();
    g.Set("naive_edges_mean", Json::Fixed(5000, 6));
    g.Set("refined_edges_mean", Json::Fixed(5000 * (1 - spec.fewer_edges_pct / 100), 6));
    g.Set("fewer_edges_pct", Json::Fixed(spec.fewer_edges_pct, 6));
    g.Set("invalid_naive_pct", Json::Fixed(10.0, 6));
    g.Set("invalid_refined_pct", Json::Fixed(spec.invalid_refined_pct, 6));
    g.Set("valid_kept_pct", Json::Fixed(81.9, 6));
    s.Set("graph", g);
    Json l = Json::Object();
    l.Set("unambiguous_pct", Json::Fixed(spec.unambiguous_pct, 6));
    l.Set("tie_pct", Json::Fixed(spec.tie_pct, 6));
    l.Set("fallback_3d_pct", Json::Fixed(20.0, 6));
    l.Set("unlabelled_pct", Json::Fixed(6.0, 6));
    s.Set("labels", l);
  } else {
    s.Set("graph", Json());
    s.Set("labels", Json());
  }
  if (spec.landmark_used_pct >= 0) {
    Json lm = Json::Object();
    Json hand = Json::Object();
    hand.Set("sought", spec.frame_sets_with_posture);
    hand.Set("used_pct", Json::Fixed(spec.landmark_used_pct, 6));
    hand.Set("on_truth_pct", Json::Fixed(spec.on_truth_pct, 6));
    lm.Set("LHand", hand);
    Json elbow = Json::Object();
    elbow.Set("sought", spec.frame_sets_with_posture);
    elbow.Set("used_pct", Json::Fixed(spec.landmark_used_pct, 6));
    elbow.Set("gated_pct", Json::Fixed(100 - spec.landmark_used_pct, 6));
    elbow.Set("truth_m", Stats(spec.ring_truth_m, spec.ring_truth_m + 0.01));
    elbow.Set("gated_truth_m", Stats(0.25, 0.3));
    lm.Set("LElbow", elbow);
    s.Set("landmarks", lm);
  } else {
    s.Set("landmarks", Json());
  }
  WriteText(dir / "summary.json", s.Dump(2) + "\n");
}

}  // namespace testing
}  // namespace mkpose
