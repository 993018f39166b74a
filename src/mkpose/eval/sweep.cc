#include "mkpose/eval/sweep.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "mkpose/eval/compare.h"
#include "mkpose/eval/results_io.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/file.h"
#include "mkpose/util/interrupt.h"
#include "mkpose/util/log.h"

extern char** environ;

namespace fs = std::filesystem;

namespace mkpose {

namespace {

bool ParseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(*v);
}

// Range values print without float noise: 0.1 + 2 * 0.1 is "0.3".
std::string FormatRangeValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.12g", v);
  if (std::string(buf) == "-0") return "0";
  return buf;
}

std::string ReadTail(const fs::path& file, int lines) {
  std::ifstream in(file);
  std::deque<std::string> tail;
  std::string line;
  while (std::getline(in, line)) {
    tail.push_back(line);
    if (static_cast<int>(tail.size()) > lines) tail.pop_front();
  }
  std::string out;
  for (const std::string& l : tail) out += "\n    " + l;
  return out;
}

std::string SettingsText(const SweepPoint& p) {
  std::string s;
  for (const auto& kv : p.settings)
    s += (s.empty() ? "" : " ") + kv.first + "=" + kv.second;
  return s;
}

Json SweepJson(const SweepOptions& o, const std::vector<GridAxis>& axes,
               const std::vector<SweepPoint>& points) {
  Json j = Json::Object();
  j.Set("sequence", o.sequences.front());  // Check(): at least one
  if (o.sequences.size() > 1) {
    Json& seqs = j.Set("sequences", Json::Array());
    for (const std::string& q : o.sequences) seqs.Push(q);
  }
  Json& extra = j.Set("extra_args", Json::Array());
  for (const std::string& a : o.extra_args) extra.Push(a);
  j.Set("threads_per_point", o.threads_per_point);
  Json& ax = j.Set("axes", Json::Array());
  for (const GridAxis& a : axes) {
    Json e = Json::Object();
    e.Set("key", a.key);
    Json& vals = e.Set("values", Json::Array());
    for (const std::string& v : a.values) vals.Push(v);
    ax.Push(e);
  }
  Json& pts = j.Set("points", Json::Array());
  for (const SweepPoint& p : points) {
    Json e = Json::Object();
    e.Set("id", p.id);
    Json& s = e.Set("settings", Json::Object());
    for (const auto& kv : p.settings) s.Set(kv.first, kv.second);
    pts.Push(e);
  }
  return j;
}

// Writes DIR/sweep.json, refusing a folder that holds another sweep: mixing
// points of two grids in one table would silently mislead.
void PrepareSweepDir(const SweepOptions& o, const std::vector<GridAxis>& axes,
                     const std::vector<SweepPoint>& points) {
  fs::create_directories(o.out_dir / "points");
  Json j = SweepJson(o, axes, points);
  fs::path file = o.out_dir / "sweep.json";
  if (fs::exists(file)) {
    Json old = ReadJsonFile(file);
    for (const char* key :
         {"sequence", "sequences", "extra_args", "axes", "threads_per_point"}) {
      if (old[key] != j[key]) {
        throw InputError(o.out_dir, std::string("holds a different sweep (its sweep.json "
                                                "differs in \"") +
                                        key +
                                        "\"); use another --out, or remove the folder "
                                        "to start again");
      }
    }
  }
  WriteJsonFile(file, j);
}

struct Loaded {
  std::vector<GridAxis> axes;
  std::vector<SweepPoint> points;
  std::vector<std::string> sequences;
};

Loaded LoadSweepJson(const fs::path& dir) {
  fs::path file = dir / "sweep.json";
  if (!fs::exists(file))
    throw InputError(file,
                     "missing: not a sweep folder (mkpose sweep --out or --emit-jobs "
                     "writes it)");
  Json j = ReadJsonFile(file);
  Loaded l;
  if (!j["axes"].is_array() || !j["points"].is_array())
    throw InputError(file, "no \"axes\" or \"points\" array");
  for (const Json& a : j["axes"].elements()) {
    if (!a["key"].is_string() || !a["values"].is_array())
      throw InputError(file, "an axis without \"key\" or \"values\"");
    GridAxis axis;
    axis.key = a["key"].AsString();
    for (const Json& v : a["values"].elements()) {
      if (!v.is_string()) throw InputError(file, "a grid value that is not a string");
      axis.values.push_back(v.AsString());
    }
    l.axes.push_back(axis);
  }
  l.points = ExpandGrid(l.axes);
  if (l.points.size() != j["points"].size())
    throw InputError(file, "\"points\" does not match the grid of \"axes\"");
  if (j["sequences"].is_array()) {
    for (const Json& q : j["sequences"].elements()) {
      if (!q.is_string()) throw InputError(file, "a sequence that is not a string");
      l.sequences.push_back(q.AsString());
    }
    if (l.sequences.size() < 2)
      throw InputError(file, "\"sequences\" has fewer than two entries");
  } else if (j["sequence"].is_string()) {
    l.sequences.push_back(j["sequence"].AsString());
  } else {
    throw InputError(file, "no \"sequence\"");
  }
  return l;
}

struct BestSpec {
  std::string figure;
  Direction direction = Direction::kLower;
};

BestSpec ParseBest(const std::string& spec) {
  BestSpec b;
  b.figure = spec;
  std::string suffix;
  size_t colon = spec.rfind(':');
  if (colon != std::string::npos) {
    b.figure = spec.substr(0, colon);
    suffix = spec.substr(colon + 1);
  }
  FigureKind kind;
  Direction dir = Direction::kNone;
  bool known = FigureTraits(b.figure, &kind, &dir);
  if (suffix == "min") {
    b.direction = Direction::kLower;
  } else if (suffix == "max") {
    b.direction = Direction::kHigher;
  } else if (!suffix.empty()) {
    throw UsageError("--best " + spec + ": the suffix must be :min or :max");
  } else if (!known || dir == Direction::kNone) {
    throw UsageError("--best " + spec +
                     ": no known better direction for this figure; add :min or :max");
  } else {
    b.direction = dir;
  }
  return b;
}

// A summary.json figure (dotted name), NaN when absent or not a number.
double FigureValue(const Json& summary, const std::string& figure) {
  const Json* j = FindDotted(summary, figure);
  return j != nullptr && j->is_number() ? j->AsNumber() : NAN;
}

// DIR/points/<id>, or <id>-s<k> (k zero-padded) with several sequences.
std::string RunFolder(const SweepPoint& p, size_t sequence, size_t sequences) {
  if (sequences <= 1) return p.id;
  const size_t width = std::max<size_t>(2, std::to_string(sequences - 1).size());
  const std::string k = std::to_string(sequence);
  return p.id + "-s" + std::string(width - k.size(), '0') + k;
}

std::string FigureCell(const std::string& figure, double v) {
  // A count stays an integer; its mean over sequences may not be one.
  return figure == "frame_sets_with_posture" && v == std::floor(v) ? FormatJsonNumber(v)
                                                                   : FormatFixed6(v);
}

void WriteOutputs(const fs::path& dir, const std::vector<GridAxis>& axes,
                  const std::vector<std::string>& sequences, SweepResult* result,
                  const std::string& best_spec) {
  std::vector<std::string> header = {"point"};
  for (const GridAxis& a : axes) header.push_back(a.key);
  for (const std::string& f : SweepFigures()) header.push_back(f);
  std::vector<std::vector<std::string>> rows;
  for (const SweepRow& r : result->rows) {
    std::vector<std::string> row = {r.point.id};
    for (const auto& kv : r.point.settings) row.push_back(kv.second);
    for (const std::string& f : SweepFigures())
      row.push_back(FigureCell(f, MeanFigure(r, f)));
    rows.push_back(row);
  }
  WriteCsv(dir / "sweep.csv", header, rows);
  if (sequences.size() > 1) {
    std::vector<std::string> runs_header = {"point", "sequence"};
    for (size_t k = 1; k < header.size(); ++k) runs_header.push_back(header[k]);
    std::vector<std::vector<std::string>> runs;
    for (const SweepRow& r : result->rows)
      for (size_t q = 0; q < r.summaries.size(); ++q) {
        std::vector<std::string> row = {r.point.id, sequences[q]};
        for (const auto& kv : r.point.settings) row.push_back(kv.second);
        for (const std::string& f : SweepFigures())
          row.push_back(FigureCell(f, FigureValue(r.summaries[q], f)));
        runs.push_back(row);
      }
    WriteCsv(dir / "sweep_runs.csv", runs_header, runs);
  }

  BestSpec best = ParseBest(best_spec);
  double best_value = NAN, best_min = NAN, best_max = NAN;
  for (size_t i = 0; i < result->rows.size(); ++i) {
    double lo = NAN, hi = NAN;
    const double v = MeanFigure(result->rows[i], best.figure, &lo, &hi);
    if (std::isnan(v)) continue;
    // Ties keep the earlier point in grid order.
    if (std::isnan(best_value) ||
        (best.direction == Direction::kLower ? v < best_value : v > best_value)) {
      best_value = v;
      best_min = lo;
      best_max = hi;
      result->best = static_cast<int>(i);
    }
  }
  std::ostringstream s;
  if (result->best < 0) {
    s << "no point has the figure " << best.figure;
  } else {
    const SweepPoint& p = result->rows[static_cast<size_t>(result->best)].point;
    s << "best point by " << best.figure << " ("
      << (best.direction == Direction::kLower ? "lower" : "higher")
      << " is better): " << p.id << " " << SettingsText(p) << " = "
      << (sequences.size() > 1 ? FormatFixed6(best_value) : FormatJsonNumber(best_value));
    if (sequences.size() > 1)
      s << " (mean of " << sequences.size() << " sequences; "
        << FormatJsonNumber(best_min) << " to " << FormatJsonNumber(best_max) << ")";
    // A best mean over a few noisy sequences can be chance: how often the
    // best point beats the first one (the defaults, when listed first)
    // sequence by sequence, and whether that split is more than chance.
    if (sequences.size() > 1 && result->best > 0) {
      const SweepRow& b = result->rows[static_cast<size_t>(result->best)];
      const SweepRow& f = result->rows.front();
      int better = 0, worse = 0, equal = 0;
      for (size_t q = 0; q < sequences.size(); ++q) {
        const double vb = FigureValue(b.summaries[q], best.figure),
                     vf = FigureValue(f.summaries[q], best.figure);
        if (std::isnan(vb) || std::isnan(vf)) continue;
        if (vb == vf)
          ++equal;
        else
          ++((best.direction == Direction::kLower) == (vb < vf) ? better : worse);
      }
      s << "; against " << f.point.id << " " << SettingsText(f.point) << ": better on "
        << better << ", worse on " << worse << ", equal on " << equal << " of "
        << better + worse + equal
        << " sequences (sign test p = " << FormatJsonNumber(SignTestP(better, worse))
        << ")";
    }
  }
  result->best_text = s.str();
  std::string text = result->best_text + '\n';
  if (result->best >= 0) {
    std::string line;
    for (const auto& kv : result->rows[static_cast<size_t>(result->best)].point.settings)
      line +=
          (line.empty() ? "--set " : " --set ") + ShellQuote(kv.first + "=" + kv.second);
    text += line + '\n';
  }
  WriteText(dir / "best.txt", text);
}

// The point's results folders, one per sequence: `runs` is point-major
// (SweepRuns), so point i's are runs [i * n, (i + 1) * n).
SweepRow LoadRow(const fs::path& dir, const SweepPoint& p,
                 const std::vector<SweepRun>& runs, size_t sequences) {
  SweepRow row;
  row.point = p;
  const size_t first = static_cast<size_t>(p.index) * sequences;
  for (size_t k = first; k < first + sequences; ++k) {
    const SweepRun& r = runs.at(k);
    fs::path folder = dir / "points" / r.folder;
    CheckResultsComplete(folder, ResultsNeed::kTables);
    row.summaries.push_back(ReadJsonFile(folder / "summary.json"));
  }
  return row;
}

std::string RunText(const SweepOptions& o, const SweepPoint& p, const SweepRun& r) {
  std::string t = "sweep point " + p.id + " (" + SettingsText(p) + ")";
  if (o.sequences.size() > 1)
    t += " on sequence " + std::to_string(r.sequence) + " " + o.sequences[r.sequence];
  return t;
}

struct Child {
  pid_t pid;
  size_t run;  // index into the sweep's runs
};

pid_t Spawn(const std::vector<std::string>& argv, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw OptionError("cannot start the runner '" + argv[0] + "': " + std::strerror(rc));
  return pid;
}

std::string ExitText(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace

GridAxis ParseGridSpec(const std::string& spec) {
  size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw UsageError("--grid " + spec + ": expected key=v1,v2,... or key=a:b:step");
  GridAxis axis;
  axis.key = spec.substr(0, eq);
  std::string rhs = spec.substr(eq + 1);
  // A range is exactly three numbers separated by ':'.
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    size_t c = rhs.find(':', start);
    parts.push_back(rhs.substr(start, c == std::string::npos ? c : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  double a, b, step;
  if (parts.size() == 3 && ParseNumber(parts[0], &a) && ParseNumber(parts[1], &b) &&
      ParseNumber(parts[2], &step)) {
    if (!(step > 0)) throw UsageError("--grid " + spec + ": the step must be > 0");
    if (b < a) throw UsageError("--grid " + spec + ": the range end is below its start");
    // The end is included when it is within a millionth of a step.
    const long n = static_cast<long>(std::floor((b - a) / step + 1e-6)) + 1;
    if (n > 100000) throw UsageError("--grid " + spec + ": more than 100000 values");
    for (long i = 0; i < n; ++i) axis.values.push_back(FormatRangeValue(a + i * step));
    return axis;
  }
  start = 0;
  for (;;) {
    size_t c = rhs.find(',', start);
    std::string v = rhs.substr(start, c == std::string::npos ? c : c - start);
    if (v.empty()) throw UsageError("--grid " + spec + ": an empty value");
    for (const std::string& seen : axis.values)  // the same point twice
      if (seen == v)
        throw UsageError("--grid " + spec + ": the value " + v + " is given twice");
    axis.values.push_back(v);
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return axis;
}

std::vector<SweepPoint> ExpandGrid(const std::vector<GridAxis>& axes) {
  std::set<std::string> keys;
  size_t total = axes.empty() ? 0 : 1;
  for (const GridAxis& a : axes) {
    if (!keys.insert(a.key).second) throw UsageError("--grid " + a.key + " given twice");
    if (a.values.empty()) throw UsageError("--grid " + a.key + " has no values");
    total *= a.values.size();
    if (total > 1000000) throw UsageError("the grid has more than a million points");
  }
  const int width = std::max<int>(4, static_cast<int>(std::to_string(total).size()));
  std::vector<SweepPoint> points;
  for (size_t i = 0; i < total; ++i) {
    SweepPoint p;
    p.index = static_cast<int>(i);
    std::string id = std::to_string(i);
    p.id = std::string(static_cast<size_t>(width) - std::min<size_t>(width, id.size()),
                       '0') +
           id;
    // Mixed radix, last axis fastest.
    size_t rest = i;
    std::vector<size_t> digits(axes.size());
    for (size_t k = axes.size(); k-- > 0;) {
      digits[k] = rest % axes[k].values.size();
      rest /= axes[k].values.size();
    }
    for (size_t k = 0; k < axes.size(); ++k)
      p.settings.emplace_back(axes[k].key, axes[k].values[digits[k]]);
    points.push_back(p);
  }
  return points;
}

const std::vector<std::string>& SweepFigures() {
  static const std::vector<std::string> figures = {
      "error_vicon_m.median",   "error_vicon_m.mean",        "error_vicon_m.p90",
      "error_truth_m.median",   "frame_sets_with_posture",   "fps",
      "graph.fewer_edges_pct",  "graph.invalid_refined_pct", "labels.unambiguous_pct",
      "graph.invalid_kept_pct", "graph.valid_kept_pct",      "labels.truth_correct_pct",
      // At the contacts, where the invalid edges kept are decided: the vote's
      // labels and the previous blob's it started from.
      "labels.truth_contact_correct_pct", "labels.truth_previous_contact_correct_pct"};
  return figures;
}

bool SweepOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION(!runner.empty(), runner.size(),
                      "> 0 (the command that runs a point)");
  MKPOSE_CHECK_OPTION(!sequences.empty(), sequences.size(), "> 0 (sequence folders)");
  for (size_t i = 0; i < sequences.size(); ++i) {
    MKPOSE_CHECK_OPTION(!sequences[i].empty(), sequences[i], "a sequence folder");
    for (size_t k = 0; k < i; ++k)
      MKPOSE_CHECK_OPTION(sequences[i] != sequences[k], sequences[i],
                          "given once (it is given twice)");
  }
  MKPOSE_CHECK_OPTION(!out_dir.empty(), out_dir, "a folder (--out)");
  MKPOSE_CHECK_OPTION_GE(jobs, 1);
  MKPOSE_CHECK_OPTION_GE(threads_per_point, 1);
  return true;
}

std::vector<SweepRun> SweepRuns(const std::vector<SweepPoint>& points, size_t sequences) {
  std::vector<SweepRun> runs;
  for (size_t i = 0; i < points.size(); ++i)
    for (size_t q = 0; q < sequences; ++q)
      runs.push_back({i, q, RunFolder(points[i], q, sequences)});
  return runs;
}

double MeanFigure(const SweepRow& row, const std::string& figure, double* min,
                  double* max) {
  double sum = 0, lo = NAN, hi = NAN;
  int n = 0;
  for (const Json& summary : row.summaries) {
    const double v = FigureValue(summary, figure);
    if (std::isnan(v)) continue;
    sum += v;
    lo = n == 0 ? v : std::min(lo, v);
    hi = n == 0 ? v : std::max(hi, v);
    ++n;
  }
  if (min != nullptr) *min = lo;
  if (max != nullptr) *max = hi;
  return n == 0 ? NAN : sum / n;
}

std::vector<std::string> PointCommand(const SweepOptions& o, const SweepPoint& p,
                                      size_t sequence) {
  if (sequence >= o.sequences.size())
    throw std::out_of_range("PointCommand: sequence " + std::to_string(sequence) +
                            " of " + std::to_string(o.sequences.size()));
  std::vector<std::string> argv = o.runner;
  argv.push_back(o.sequences[sequence]);
  argv.push_back("--out");
  argv.push_back(
      fs::absolute(o.out_dir / "points" / RunFolder(p, sequence, o.sequences.size()))
          .lexically_normal()
          .string());
  for (const auto& kv : p.settings) {
    argv.push_back("--set");
    argv.push_back(kv.first + "=" + kv.second);
  }
  for (const std::string& a : o.extra_args) argv.push_back(a);
  argv.push_back("--threads");
  argv.push_back(std::to_string(o.threads_per_point));
  return argv;
}

std::string ShellQuote(const std::string& w) {
  if (!w.empty() &&
      w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                          "0123456789_-+=/.,:@%") == std::string::npos)
    return w;
  std::string q = "'";
  for (char c : w) {
    if (c == '\'')
      q += "'\\''";
    else
      q.push_back(c);
  }
  return q + "'";
}

SweepResult RunSweepGrid(const SweepOptions& o, const std::vector<GridAxis>& axes) {
  std::string why;
  if (!o.Check(&why)) throw OptionError(why);
  ParseBest(o.best_figure);  // a bad --best fails before hours of work
  std::vector<SweepPoint> points = ExpandGrid(axes);
  if (points.empty()) throw UsageError("no --grid given");
  PrepareSweepDir(o, axes, points);
  const std::vector<SweepRun> runs = SweepRuns(points, o.sequences.size());

  SweepResult result;
  std::vector<size_t> todo;
  int runs_done = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (IsCompleteResults(o.out_dir / "points" / runs[i].folder))
      ++runs_done;
    else
      todo.push_back(i);
  }
  // A point counts as skipped (ran) when all its runs were done (have run).
  std::vector<int> left(points.size(), 0);
  for (size_t i : todo) ++left[runs[i].point];
  for (int n : left)
    if (n == 0) ++result.skipped;
  if (runs_done > 0)
    LogInfo("sweep: " + std::to_string(runs_done) + " of " + std::to_string(runs.size()) +
            " runs already done, skipped");

  Progress progress("sweep", static_cast<int64_t>(runs.size()));
  int64_t done = runs_done;
  if (o.progress) progress.Update(done);
  std::vector<Child> running;
  size_t next = 0;
  std::string failure;
  while ((next < todo.size() && failure.empty()) || !running.empty()) {
    while (failure.empty() && next < todo.size() &&
           static_cast<int>(running.size()) < o.jobs) {
      const SweepRun& r = runs[todo[next]];
      fs::path folder = o.out_dir / "points" / r.folder;
      // Leftovers of a killed run of this point (our own folder) are stale.
      fs::path partial = folder;
      partial += ".partial";
      fs::remove_all(partial);
      fs::remove_all(folder);
      fs::path log = o.out_dir / "points" / (r.folder + ".log");
      running.push_back(
          {Spawn(PointCommand(o, points[r.point], r.sequence), log), todo[next]});
      ++next;
    }
    int status = 0;
    // Polled, so that an interrupt of the sweep alone (not of its runs, as
    // Ctrl-C at a terminal does) ends the runs too and leaves nothing.
    pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0) {
      if (InterruptSignal() != 0) {
        for (const Child& c : running) kill(c.pid, SIGTERM);  // our own children only
        for (const Child& c : running) waitpid(c.pid, &status, 0);
        throw Interrupted();
      }
      usleep(20000);
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw OptionError(std::string("waitpid: ") + std::strerror(errno));
    }
    size_t k = 0;
    while (k < running.size() && running[k].pid != pid) ++k;
    if (k == running.size()) continue;  // not one of ours
    const SweepRun& r = runs[running[k].run];
    const SweepPoint& p = points[r.point];
    running.erase(running.begin() + static_cast<long>(k));
    fs::path log = o.out_dir / "points" / (r.folder + ".log");
    if (!failure.empty()) continue;  // already failing: just reap
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      failure = RunText(o, p, r) + " failed with " + ExitText(status) + "; its log " +
                log.string() + " ends:" + ReadTail(log, 15);
      for (const Child& c : running) kill(c.pid, SIGTERM);  // our own children only
      continue;
    }
    if (!IsCompleteResults(o.out_dir / "points" / r.folder)) {
      failure = RunText(o, p, r) +
                ": the runner exited 0 but left no complete results folder; its log " +
                log.string() + " ends:" + ReadTail(log, 15);
      for (const Child& c : running) kill(c.pid, SIGTERM);
      continue;
    }
    if (--left[r.point] == 0) ++result.ran;
    ++done;
    if (o.progress) progress.Update(done);
  }
  if (o.progress) progress.Finish();
  ThrowIfInterrupted();  // the runs' own failures were the interrupt's
  if (!failure.empty()) throw OptionError(failure);

  for (const SweepPoint& p : points)
    result.rows.push_back(LoadRow(o.out_dir, p, runs, o.sequences.size()));
  WriteOutputs(o.out_dir, axes, o.sequences, &result, o.best_figure);
  return result;
}

int EmitSweepJobs(const SweepOptions& o, const std::vector<GridAxis>& axes,
                  const fs::path& job_file) {
  std::string why;
  if (!o.Check(&why)) throw OptionError(why);
  std::vector<SweepPoint> points = ExpandGrid(axes);
  if (points.empty()) throw UsageError("no --grid given");
  PrepareSweepDir(o, axes, points);
  std::ofstream out(job_file, std::ios::trunc);
  if (!out) throw InputError(job_file, "cannot be written");
  int lines = 0;
  for (const SweepRun& r : SweepRuns(points, o.sequences.size())) {
    if (IsCompleteResults(o.out_dir / "points" / r.folder)) continue;
    std::string line;
    for (const std::string& a : PointCommand(o, points[r.point], r.sequence))
      line += (line.empty() ? "" : " ") + ShellQuote(a);
    out << line << '\n';
    ++lines;
  }
  out.flush();
  if (!out) throw InputError(job_file, "write error");
  return lines;
}

SweepResult CollectSweep(const fs::path& dir, const std::string& best_figure) {
  ParseBest(best_figure);
  Loaded l = LoadSweepJson(dir);
  const std::vector<SweepRun> runs = SweepRuns(l.points, l.sequences.size());
  std::vector<std::string> missing;
  for (const SweepRun& r : runs)
    if (!IsCompleteResults(dir / "points" / r.folder)) missing.push_back(r.folder);
  if (!missing.empty()) {
    std::string list;
    for (size_t i = 0; i < missing.size() && i < 20; ++i) list += " " + missing[i];
    if (missing.size() > 20) list += " ...";
    const bool several = l.sequences.size() > 1;
    throw InputError(
        dir / "points",
        std::to_string(missing.size()) + " of " + std::to_string(runs.size()) +
            (several ? " runs (points x sequences)" : " points") +
            " have no complete results folder:" + list + " (run their job lines again)");
  }
  SweepResult result;
  for (const SweepPoint& p : l.points)
    result.rows.push_back(LoadRow(dir, p, runs, l.sequences.size()));
  result.skipped = static_cast<int>(l.points.size());
  WriteOutputs(dir, l.axes, l.sequences, &result, best_figure);
  return result;
}

}  // namespace mkpose
