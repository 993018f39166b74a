#include "mkpose/eval/report.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "mkpose/eval/sweep.h"
#include "mkpose/geometry/body.h"
#include "mkpose/util/error.h"

namespace fs = std::filesystem;

namespace mkpose {

namespace {

std::string Fmt(const char* format, double v) {
  if (std::isnan(v)) return "-";
  char buf[128];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

std::string PlusMinus(double a, double b, const char* format) {
  if (std::isnan(a)) return "-";
  if (std::isnan(b)) return Fmt(format, a);
  return Fmt(format, a) + " ± " + Fmt(format, b);
}

struct MeanStd {
  double mean = NAN, std = NAN;
  int n = 0;
};

MeanStd Moments(const std::vector<double>& v) {
  MeanStd m;
  m.n = static_cast<int>(v.size());
  if (v.empty()) return m;
  double s = 0;
  for (double x : v) s += x;
  m.mean = s / v.size();
  double q = 0;
  for (double x : v) q += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(q / v.size());
  return m;
}

// One ms_total per frame set (several subjects share a frame set's timing).
std::vector<double> FrameSetTotals(const ResultsFolder& r) {
  std::vector<double> out;
  if (!r.has_frames) return out;
  int fs_col = r.frames.Column("frame_set"), total = r.frames.Column("ms_total");
  if (fs_col < 0 || total < 0) return out;
  std::set<std::string> seen;
  for (size_t i = 0; i < r.frames.rows.size(); ++i) {
    if (!seen.insert(r.frames.rows[i][static_cast<size_t>(fs_col)]).second) continue;
    double v = r.frames.Number(i, total);
    if (!std::isnan(v)) out.push_back(v);
  }
  return out;
}

double LatencyCell(const ResultsFolder& r, const std::string& stage,
                   const std::string& column) {
  if (!r.has_latency) return NAN;
  int s = r.latency.Column("stage"), c = r.latency.Column(column);
  if (s < 0 || c < 0) return NAN;
  for (size_t i = 0; i < r.latency.rows.size(); ++i)
    if (r.latency.rows[i][static_cast<size_t>(s)] == stage) return r.latency.Number(i, c);
  return NAN;
}

std::string Count(double v) { return std::isnan(v) ? "-" : Fmt("%.0f", v); }

ReportTable Headline(const ResultsFolder& r) {
  ReportTable t;
  t.title = "Headline figures beside the paper's (sec. 3)";
  t.header = {"figure", "ours", "paper"};
  auto row = [&](std::string a, std::string b, std::string c) {
    t.rows.push_back({std::move(a), std::move(b), std::move(c)});
  };
  row("median joint error vs Vicon, ± std (m)",
      PlusMinus(r.Figure("error_vicon_m.median"), r.Figure("error_vicon_m.std"), "%.3f"),
      "0.149 ± 0.082 (T-pose, Fig. 3)");
  row("mean / p90 joint error vs Vicon (m)",
      Fmt("%.3f", r.Figure("error_vicon_m.mean")) + " / " +
          Fmt("%.3f", r.Figure("error_vicon_m.p90")),
      "-");
  if (!std::isnan(r.Figure("error_truth_m.median")))
    row("median joint error vs truth, ± std (m)",
        PlusMinus(r.Figure("error_truth_m.median"), r.Figure("error_truth_m.std"),
                  "%.3f"),
        "- (no ground truth skeleton)");
  row("frame sets with a posture / all",
      Count(r.Figure("frame_sets_with_posture")) + " / " + Count(r.Figure("frame_sets")),
      "-");
  MeanStd lat = Moments(FrameSetTotals(r));
  row("latency, frames to posture, mean ± std (ms)", PlusMinus(lat.mean, lat.std, "%.2f"),
      "570.40 ± 121.68");
  row("latency median / p90 (ms)",
      Fmt("%.2f", r.Figure("latency_ms.median")) + " / " +
          Fmt("%.2f", r.Figure("latency_ms.p90")),
      "-");
  row("rate (frame sets per second)", Fmt("%.2f", r.Figure("fps")), "8.37 ± 3.25 Hz");
  row("cumulative latency after blob tracking (ms)",
      Fmt("%.2f", LatencyCell(r, "blobs", "cumulative_median_ms")), "~276.80 (Fig. 1)");
  row("cumulative latency after labelling previous blob points (ms)",
      Fmt("%.2f", LatencyCell(r, "label", "cumulative_median_ms")), "~588.70 (Fig. 1)");
  const Json& g = r.summary["graph"];
  if (g.is_object()) {
    row("refined GDG: fewer edges than naive (%)",
        Fmt("%.1f", r.Figure("graph.fewer_edges_pct")), "~24");
    row("invalid edges in the naive / refined GDG (%)",
        Fmt("%.1f", r.Figure("graph.invalid_naive_pct")) + " / " +
            Fmt("%.1f", r.Figure("graph.invalid_refined_pct")),
        "- / ~3 (sec. 3)");
    row("invalid edges kept by the refinement (%)",
        Fmt("%.1f", r.Figure("graph.invalid_kept_pct")), "-");
    row("valid edges kept by the refinement (%)",
        Fmt("%.1f", r.Figure("graph.valid_kept_pct")), "-");
  } else {
    row("refined GDG (sec. 2.2)", "MVS off or not available",
        "~24 % fewer edges, ~3 % invalid");
  }
  if (r.summary["labels"].is_object()) {
    row("MVS unambiguous labels (%)", Fmt("%.1f", r.Figure("labels.unambiguous_pct")),
        "~61");
    row("MVS ties (%)", Fmt("%.1f", r.Figure("labels.tie_pct")), "~13");
    row("MVS no vote, 3D fallback / unlabelled (%)",
        Fmt("%.1f", r.Figure("labels.fallback_3d_pct")) + " / " +
            Fmt("%.1f", r.Figure("labels.unlabelled_pct")),
        "-");
    // Against the truth labels (absent without them): the vote's labels
    // ("labels.truth_*"), then the previous blob's it started from.
    auto truth_rows = [&](const std::string& which, const std::string& title,
                          const std::string& contact_title) {
      const std::string key = "labels.truth_" + which;
      if (!std::isnan(r.Figure(key + "correct_pct")))
        row(title, Fmt("%.1f", r.Figure(key + "correct_pct")), "-");
      if (!std::isnan(r.Figure(key + "contact_correct_pct")))
        row(contact_title,
            Fmt("%.1f", r.Figure(key + "contact_correct_pct")) + " / " +
                Fmt("%.1f", r.Figure(key + "contact_incompatible_pct")),
            "-");
    };
    truth_rows("", "MVS labels matching the truth (%)",
               "at the contacts: right / non-adjacent segment (%)");
    truth_rows("previous_", "previous blob's labels matching the truth, before the vote (%)",
               "at its contacts: right / non-adjacent segment (%)");
    if (!std::isnan(r.Figure("labels.truth_votes_inherited_pct")))
      row("camera votes for a non-adjacent segment (%): inherited / spilled (% of them)",
          Fmt("%.2f", r.Figure("labels.truth_votes_incompatible_pct")) + ": " +
              Fmt("%.1f", r.Figure("labels.truth_votes_inherited_pct")) + " / " +
              Fmt("%.1f", r.Figure("labels.truth_votes_spilled_pct")),
          "-");
  }
  return t;
}

ReportTable Outcomes(const ResultsFolder& r) {
  ReportTable t;
  t.title = "Frame sets by outcome";
  t.header = {"outcome", "frame sets"};
  for (const char* k :
       {"frame_sets", "frame_sets_initialisation", "frame_sets_with_posture",
        "frame_sets_no_human", "frame_sets_not_initialised", "frame_sets_fit_failed",
        "frame_sets_lost"}) {
    if (r.summary.Find(k) != nullptr) t.rows.push_back({k, Count(r.Figure(k))});
  }
  return t;
}

ReportTable Joints(const ResultsFolder& r) {
  ReportTable t;
  t.title = "Per-joint error vs Vicon (joints.csv; like Fig. 3)";
  t.header = {"subject", "joint", "median m", "mean m",
              "std m",   "p90 m", "frames",   "truth median m"};
  for (const JointRow& j : r.joints) {
    t.rows.push_back({j.subject, j.joint, Fmt("%.3f", j.median_m), Fmt("%.3f", j.mean_m),
                      Fmt("%.3f", j.std_m), Fmt("%.3f", j.p90_m), Count(j.frames),
                      Fmt("%.3f", j.truth_median_m)});
  }
  return t;
}

ReportTable Latency(const ResultsFolder& r) {
  ReportTable t;
  t.title = "Latency per stage along the data flow (latency.csv; Fig. 1)";
  t.header = {"stage", "median ms", "p90 ms", "max ms", "cumulative median ms"};
  const CsvTable& l = r.latency;
  int cols[5] = {l.Column("stage"), l.Column("median_ms"), l.Column("p90_ms"),
                 l.Column("max_ms"), l.Column("cumulative_median_ms")};
  if (cols[0] < 0) return t;
  for (size_t i = 0; i < l.rows.size(); ++i) {
    std::vector<std::string> row = {l.rows[i][static_cast<size_t>(cols[0])]};
    for (int k = 1; k < 5; ++k)
      row.push_back(cols[k] < 0 ? "-" : Fmt("%.2f", l.Number(i, cols[k])));
    t.rows.push_back(row);
  }
  return t;
}

// Means per posture graph of graph.csv's counts (sec. 2.2 rules a, b, c).
ReportTable GraphTable(const ResultsFolder& r) {
  ReportTable t;
  t.title =
      "Geodesic distance graph, mean per posture graph (graph.csv; sec. 2.2, Fig. 2)";
  t.header = {"figure", "mean", "total"};
  const CsvTable& g = r.graph;
  for (const char* c :
       {"naive_edges", "refined_edges", "rejected_a", "rejected_b", "rejected_c",
        "contact_removed",
        "invalid_naive", "invalid_refined", "valid_naive", "valid_refined"}) {
    int col = g.Column(c);
    if (col < 0) continue;
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < g.rows.size(); ++i) {
      double v = g.Number(i, col);
      if (std::isnan(v)) continue;
      sum += v;
      ++n;
    }
    t.rows.push_back({c, n ? Fmt("%.1f", sum / n) : "-", n ? Fmt("%.0f", sum) : "-"});
  }
  t.rows.push_back(
      {"posture graphs", Fmt("%.0f", static_cast<double>(g.rows.size())), ""});
  return t;
}

ReportTable LabelsTable(const ResultsFolder& r) {
  ReportTable t;
  t.title = "Multi-view voting of the current blob's points (labels.csv; sec. 2.1)";
  t.header = {"outcome", "points", "% of points"};
  const CsvTable& l = r.labels;
  double totals[5] = {0, 0, 0, 0, 0};
  const char* cols[5] = {"points", "unambiguous", "tie", "fallback_3d", "unlabelled"};
  for (int k = 0; k < 5; ++k) {
    int c = l.Column(cols[k]);
    if (c < 0) continue;
    for (size_t i = 0; i < l.rows.size(); ++i) {
      double v = l.Number(i, c);
      if (!std::isnan(v)) totals[k] += v;
    }
  }
  for (int k = 1; k < 5; ++k)
    t.rows.push_back({cols[k], Fmt("%.0f", totals[k]),
                      totals[0] > 0 ? Fmt("%.1f", 100 * totals[k] / totals[0]) : "-"});
  t.rows.push_back({"points", Fmt("%.0f", totals[0]), "100.0"});
  return t;
}

std::string Pad(const std::string& s, size_t w, bool right) {
  // Width in code points, so that "±" lines up.
  size_t len = 0;
  for (unsigned char c : s) len += (c & 0xC0) != 0x80;
  if (len >= w) return s;
  return right ? std::string(w - len, ' ') + s : s + std::string(w - len, ' ');
}

size_t Width(const std::string& s) {
  size_t len = 0;
  for (unsigned char c : s) len += (c & 0xC0) != 0x80;
  return len;
}

std::string Quote(const std::string& w) { return ShellQuote(w); }

}  // namespace

// Numbers right-aligned, words left: a column is numeric when every cell
// that is not "-" starts with a digit.
std::vector<bool> NumericColumns(const ReportTable& t) {
  std::vector<bool> numeric(t.header.size(), true);
  for (const auto& r : t.rows)
    for (size_t c = 0; c < r.size() && c < numeric.size(); ++c)
      if (r[c] != "-" && !r[c].empty() && !(r[c][0] >= '0' && r[c][0] <= '9'))
        numeric[c] = false;
  if (!numeric.empty()) numeric[0] = false;
  return numeric;
}

std::string RenderText(const ReportTable& t) {
  std::vector<size_t> w(t.header.size(), 0);
  for (size_t c = 0; c < t.header.size(); ++c) w[c] = Width(t.header[c]);
  for (const auto& r : t.rows)
    for (size_t c = 0; c < r.size() && c < w.size(); ++c)
      w[c] = std::max(w[c], Width(r[c]));
  const std::vector<bool> numeric = NumericColumns(t);
  std::ostringstream s;
  s << t.title << '\n';
  auto line = [&](const std::vector<std::string>& cells) {
    std::string l;
    for (size_t c = 0; c < cells.size() && c < w.size(); ++c)
      l += "  " + Pad(cells[c], w[c], numeric[c]);
    while (!l.empty() && l.back() == ' ') l.pop_back();
    s << l << '\n';
  };
  line(t.header);
  for (const auto& r : t.rows) line(r);
  return s.str();
}

std::string RenderMarkdown(const ReportTable& t) {
  const std::vector<bool> numeric = NumericColumns(t);
  std::ostringstream s;
  if (!t.title.empty()) s << "### " << t.title << "\n\n";
  s << '|';
  for (const std::string& h : t.header) s << ' ' << h << " |";
  s << "\n|";
  for (size_t c = 0; c < t.header.size(); ++c) s << (numeric[c] ? "---:|" : "---|");
  s << '\n';
  for (const auto& r : t.rows) {
    s << '|';
    for (const std::string& cell : r) s << ' ' << cell << " |";
    s << '\n';
  }
  return s.str();
}

// Per truth segment, the share of its points the vote labelled with it
// (summary.json labels.truth_correct_by_segment_pct; sequences with truth).
ReportTable LabelSegmentsTable(const ResultsFolder& r) {
  ReportTable t;
  t.title = "MVS labels against the truth, by segment (summary.json)";
  t.header = {"segment", "labelled with it (%)"};
  for (int k = 1; k <= kNumSegments; ++k)
    t.rows.push_back(
        {SegmentName(k),
         Fmt("%.1f", r.Figure(std::string("labels.truth_correct_by_segment_pct.") +
                              SegmentName(k)))});
  return t;
}

// The landmark stage per landmark (summary.json landmarks; runs that sought
// landmarks): how often each was used or its ring gated, the rings' distance
// to their truth joints, the primaries on their own limb end.
ReportTable LandmarksTable(const ResultsFolder& r) {
  ReportTable t;
  t.title = "Landmarks (summary.json)";
  t.header = {"landmark",
              "used (%)",
              "gated (%)",
              "ring to truth joint, median / p90 (m)",
              "gated ring to truth joint, median (m)",
              "on its limb end (%)"};
  for (const auto& [name, e] : r.summary["landmarks"].items()) {
    const std::string k = "landmarks." + name + ".";
    const double p90 = r.Figure(k + "truth_m.p90");
    t.rows.push_back({name, Fmt("%.1f", r.Figure(k + "used_pct")),
                      Fmt("%.1f", r.Figure(k + "gated_pct")),
                      Fmt("%.3f", r.Figure(k + "truth_m.median")) +
                          (std::isnan(p90) ? "" : " / " + Fmt("%.3f", p90)),
                      Fmt("%.3f", r.Figure(k + "gated_truth_m.median")),
                      Fmt("%.1f", r.Figure(k + "on_truth_pct"))});
  }
  return t;
}

ReportTable ContactTable(const Json& graph, size_t max_rows) {
  ReportTable t;
  t.title = "Invalid edges by contact (summary.json graph.invalid_by_contact)";
  t.header = {"contact", "naive edges", "refined edges", "kept (%)"};
  if (!graph.is_object() || !graph["invalid_by_contact"].is_object()) return t;
  const auto& items = graph["invalid_by_contact"].items();  // most naive edges first
  double rest_naive = 0, rest_refined = 0;
  size_t rest = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    const Json& e = items[i].second;
    const double n = e["naive"].AsNumber(), m = e["refined"].AsNumber();
    if (i < max_rows) {
      t.rows.push_back({items[i].first, Fmt("%.0f", n), Fmt("%.0f", m),
                        n > 0 ? Fmt("%.1f", 100 * m / n) : "-"});
    } else {
      rest_naive += n;
      rest_refined += m;
      ++rest;
    }
  }
  if (rest > 0)
    t.rows.push_back(
        {"the other " + std::to_string(rest), Fmt("%.0f", rest_naive),
         Fmt("%.0f", rest_refined),
         rest_naive > 0 ? Fmt("%.1f", 100 * rest_refined / rest_naive) : "-"});
  return t;
}

std::vector<ReportTable> ReportTables(const ResultsFolder& r) {
  std::vector<ReportTable> tables = {Headline(r), Outcomes(r), Joints(r)};
  if (r.has_latency) tables.push_back(Latency(r));
  if (r.has_graph) tables.push_back(GraphTable(r));
  if (ReportTable c = ContactTable(r.summary["graph"]); !c.rows.empty())
    tables.push_back(std::move(c));
  if (r.has_labels) tables.push_back(LabelsTable(r));
  if (!std::isnan(r.Figure("labels.truth_correct_pct")))
    tables.push_back(LabelSegmentsTable(r));
  if (r.summary["landmarks"].is_object()) tables.push_back(LandmarksTable(r));
  return tables;
}

std::string ReportMarkdown(const ResultsFolder& r, const PlotNotes& plots) {
  std::ostringstream s;
  std::string name = r.config.Get("sequence_name");
  if (name.empty() && r.summary["sequence"].is_string())
    name = r.summary["sequence"].AsString();
  s << "# mkpose report: " << name << "\n\n";
  s << "- sequence: `" << r.config.Get("sequence") << "`\n";
  s << "- mkpose " << r.config.Get("mkpose_version") << ", threads "
    << r.config.Get("threads") << ", until " << r.config.Get("until") << "\n";
  const Json& mvs = r.summary["mvs_enabled"];
  if (mvs.is_bool())
    s << "- multi-view voting (sec. 2.1): " << (mvs.AsBool() ? "on" : "off") << "\n";
  s << "- the paper's figures are for its T-pose sequence on real Kinects (sec. 3); "
       "ours are for this sequence\n\n";
  s << "## Tables\n\n";
  for (const ReportTable& t : ReportTables(r)) s << RenderMarkdown(t) << '\n';
  s << "## Plots\n\n";
  struct Caption {
    const char* prefix;
    const char* text;
  };
  const Caption captions[] = {
      {"joint_errors", "Median error per joint with p90 whiskers (like Fig. 3)"},
      {"error_over_time", "Error over time of the extremities"},
      {"latency", "Latency per stage, cumulative along the data flow (like Fig. 1)"},
      {"graph",
       "Naive (left) and MVS-refined (right) geodesic distance graph, invalid "
       "edges in red (like Fig. 2)"},
      {"overlay",
       "Fitted skeleton (green) and Vicon skeleton (yellow) over a Kinect colour "
       "frame (like Fig. 4)"}};
  for (const std::string& file : plots.written) {
    const char* caption = "";
    for (const Caption& c : captions)
      if (file.rfind(c.prefix, 0) == 0) caption = c.text;
    s << "![" << caption << "](plots/" << file << ")\n\n*" << caption << "* (`plots/"
      << file << "`)\n\n";
  }
  for (const std::string& note : plots.skipped) s << "- skipped " << note << '\n';
  if (!plots.error.empty()) s << "- plots failed: " << plots.error << '\n';
  if (plots.written.empty() && plots.skipped.empty() && plots.error.empty())
    s << "- no plots (run `mkpose report` without --no-plots)\n";
  return s.str();
}

fs::path FindScriptsDir() {
  std::vector<fs::path> tried;
  auto has = [&](const fs::path& dir) {
    tried.push_back(dir);
    std::error_code ec;
    return fs::exists(dir / "plots.py", ec);
  };
  if (const char* env = std::getenv("MKPOSE_SCRIPTS_DIR")) {
    if (has(env)) return env;
    throw InputError(fs::path(env) / "plots.py", "missing (MKPOSE_SCRIPTS_DIR is set)");
  }
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    fs::path bin = exe.parent_path();
    if (has((bin / ".." / ".." / "scripts").lexically_normal())) return tried.back();
    if (has((bin / ".." / "share" / "mkpose" / "scripts").lexically_normal()))
      return tried.back();
  }
#ifdef MKPOSE_EVAL_SOURCE_DIR
  if (has(fs::path(MKPOSE_EVAL_SOURCE_DIR) / "scripts")) return tried.back();
#endif
  std::string list;
  for (const fs::path& p : tried) list += " " + p.string();
  throw InputError("plots.py", "not found in" + list + "; set MKPOSE_SCRIPTS_DIR");
}

PlotNotes ExistingPlots(const fs::path& dir) {
  PlotNotes n;
  std::error_code ec;
  if (!fs::is_directory(dir / "plots", ec)) return n;
  for (const auto& e : fs::directory_iterator(dir / "plots", ec))
    if (e.path().extension() == ".png") n.written.push_back(e.path().filename().string());
  std::sort(n.written.begin(), n.written.end());
  return n;
}

PlotNotes DrawPlots(const fs::path& results_dir, const PlotOptions& o) {
  std::string python = o.python;
  if (python.empty()) {
    if (const char* env = std::getenv("MKPOSE_PYTHON"))
      python = env;
    else if (access("/usr/bin/python3", X_OK) == 0)
      python = "/usr/bin/python3";
    else
      python = "python3";
  }
  fs::path scripts = o.scripts_dir.empty() ? FindScriptsDir() : fs::path(o.scripts_dir);
  fs::path script = scripts / "plots.py";
  if (!fs::exists(script)) throw InputError(script, "missing");
  std::string cmd = Quote(python) + " " + Quote(script.string()) + " " +
                    Quote(results_dir.string()) + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) throw InputError(script, "cannot run " + python);
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  int status = pclose(pipe);
  int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  if (code == 127)
    throw InputError(python,
                     "not found: install python3 and python3-matplotlib "
                     "(apt-get install python3-matplotlib) or set MKPOSE_PYTHON");
  if (code == 3)  // plots.py: matplotlib cannot be imported
    throw InputError(python,
                     "cannot import matplotlib: apt-get install python3-matplotlib "
                     "or set MKPOSE_PYTHON to a Python that has it (" +
                         out.substr(0, out.find('\n')) + ")");
  PlotNotes notes;
  std::istringstream lines(out);
  std::string line, other;
  while (std::getline(lines, line)) {
    if (line.rfind("wrote ", 0) == 0)
      notes.written.push_back(line.substr(6));
    else if (line.rfind("skip ", 0) == 0)
      notes.skipped.push_back(line.substr(5));
    else
      other += (other.empty() ? "" : "\n") + line;
  }
  if (code != 0)
    notes.error = "plots.py exited with status " + std::to_string(code) +
                  (other.empty() ? "" : ":\n" + other);
  return notes;
}

}  // namespace mkpose
