#include "mkpose/eval/compare.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

namespace {

struct HeadlineFigure {
  const char* name;
  FigureKind kind;
  Direction direction;
};

// The headline figures of summary.json (shared/DESIGN.md, docs/RESULTS.md).
const HeadlineFigure kHeadline[] = {
    {"error_vicon_m.median", FigureKind::kError, Direction::kLower},
    {"error_vicon_m.mean", FigureKind::kError, Direction::kLower},
    {"error_vicon_m.std", FigureKind::kError, Direction::kLower},
    {"error_vicon_m.p90", FigureKind::kError, Direction::kLower},
    {"error_truth_m.median", FigureKind::kError, Direction::kLower},
    {"error_truth_m.mean", FigureKind::kError, Direction::kLower},
    {"error_truth_m.std", FigureKind::kError, Direction::kLower},
    {"error_truth_m.p90", FigureKind::kError, Direction::kLower},
    {"frame_sets", FigureKind::kCount, Direction::kNone},
    {"frame_sets_with_posture", FigureKind::kCount, Direction::kHigher},
    {"frame_sets_no_human", FigureKind::kCount, Direction::kLower},
    {"frame_sets_not_initialised", FigureKind::kCount, Direction::kLower},
    {"frame_sets_fit_failed", FigureKind::kCount, Direction::kLower},
    {"frame_sets_lost", FigureKind::kCount, Direction::kLower},
    {"fps", FigureKind::kTiming, Direction::kHigher},
    {"latency_ms.median", FigureKind::kTiming, Direction::kLower},
    {"latency_ms.p90", FigureKind::kTiming, Direction::kLower},
    // sec. 2.2 / 3: the refinement should drop invalid edges and keep valid ones;
    // how many edges it drops overall has no better direction of its own.
    {"graph.naive_edges_mean", FigureKind::kCount, Direction::kNone},
    {"graph.refined_edges_mean", FigureKind::kCount, Direction::kNone},
    {"graph.fewer_edges_pct", FigureKind::kPercent, Direction::kNone},
    {"graph.invalid_naive_pct", FigureKind::kPercent, Direction::kNone},
    {"graph.invalid_refined_pct", FigureKind::kPercent, Direction::kLower},
    {"graph.invalid_kept_pct", FigureKind::kPercent, Direction::kLower},
    {"graph.rejected_a_pct", FigureKind::kPercent, Direction::kNone},
    {"graph.rejected_b_pct", FigureKind::kPercent, Direction::kNone},
    {"graph.rejected_c_pct", FigureKind::kPercent, Direction::kNone},
    {"graph.contact_removed_pct", FigureKind::kPercent, Direction::kNone},
    {"graph.valid_kept_pct", FigureKind::kPercent, Direction::kHigher},
    // sec. 2.1 / 3: unambiguous votes are the MVS working; ties and the 3D
    // fallback are how it copes, unlabelled points are lost.
    {"labels.unambiguous_pct", FigureKind::kPercent, Direction::kHigher},
    {"labels.tie_pct", FigureKind::kPercent, Direction::kNone},
    {"labels.fallback_3d_pct", FigureKind::kPercent, Direction::kNone},
    {"labels.unlabelled_pct", FigureKind::kPercent, Direction::kLower},
    // Against the truth labels (synthetic sequences): the vote's accuracy.
    {"labels.truth_correct_pct", FigureKind::kPercent, Direction::kHigher},
    {"labels.truth_contact_correct_pct", FigureKind::kPercent, Direction::kHigher},
    {"labels.truth_contact_incompatible_pct", FigureKind::kPercent, Direction::kLower},
    // The previous blob's labels the vote started from: where label errors
    // begin (the previous posture's capsules) rather than where they spread.
    {"labels.truth_previous_correct_pct", FigureKind::kPercent, Direction::kHigher},
    {"labels.truth_previous_contact_correct_pct", FigureKind::kPercent,
     Direction::kHigher},
    {"labels.truth_previous_contact_incompatible_pct", FigureKind::kPercent,
     Direction::kLower},
    // The single camera votes for a non-adjacent segment, and whether they came
    // from the previous blob's labels or crossed from another part (shares of
    // them, so neither is better).
    {"labels.truth_votes_incompatible_pct", FigureKind::kPercent, Direction::kLower},
    {"labels.truth_votes_inherited_pct", FigureKind::kPercent, Direction::kNone},
    {"labels.truth_votes_spilled_pct", FigureKind::kPercent, Direction::kNone},
};

const char* kClasses[] = {"errors", "counts", "percentages", "timings"};

const char* ClassOf(FigureKind k) {
  switch (k) {
    case FigureKind::kError:
      return "errors";
    case FigureKind::kCount:
      return "counts";
    case FigureKind::kPercent:
      return "percentages";
    case FigureKind::kTiming:
      return "timings";
  }
  return "";
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct ParsedTolerance {
  std::string key;
  bool info = false;
  bool relative = false;
  double value = 0;
  std::string text;
};

ParsedTolerance ParseTolerance(const std::string& assignment) {
  size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size())
    throw OptionError("--tolerance " + assignment +
                      ": expected key=value (value: 0.01, 10% or info)");
  ParsedTolerance t;
  t.key = assignment.substr(0, eq);
  t.text = assignment.substr(eq + 1);
  if (t.text == "info") {
    t.info = true;
    return t;
  }
  std::string number = t.text;
  if (number.back() == '%') {
    t.relative = true;
    number.pop_back();
  }
  char* end = nullptr;
  double v = std::strtod(number.c_str(), &end);
  if (number.empty() || *end != '\0' || !std::isfinite(v) || v < 0)
    throw OptionError("--tolerance " + assignment + ": value '" + t.text +
                      "' must be a number >= 0, a percentage like 10% or info");
  t.value = t.relative ? v / 100.0 : v;
  return t;
}

std::string FormatValue(double v, FigureKind kind) {
  if (std::isnan(v)) return "-";
  char buf[64];
  switch (kind) {
    case FigureKind::kError:
      std::snprintf(buf, sizeof(buf), "%.6f", v);
      break;
    case FigureKind::kCount:
      if (v == std::floor(v))
        std::snprintf(buf, sizeof(buf), "%.0f", v);
      else
        std::snprintf(buf, sizeof(buf), "%.2f", v);
      break;
    case FigureKind::kPercent:
    case FigureKind::kTiming:
      std::snprintf(buf, sizeof(buf), "%.2f", v);
      break;
  }
  return buf;
}

// The result's better / same / worse / other counts (CompareResult and
// SetCompareResult alike).
template <typename Result>
void CountVerdict(Verdict v, Result* r) {
  switch (v) {
    case Verdict::kBetter:
      ++r->better;
      break;
    case Verdict::kSame:
      ++r->same;
      break;
    case Verdict::kWorse:
      ++r->worse;
      break;
    default:
      ++r->other;
  }
}

// --side-by-side without --all-joints: the headline figures and each
// subject's All row, not every joint (single and set tables alike).
template <typename Figure>
bool LeftOutOfHeadline(const Figure& f, bool headline_only) {
  return headline_only && f.per_joint && f.name.find(".All.") == std::string::npos;
}

// A sign test's p in the set tables.
std::string FormatP(double p) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4f", p);
  return buf;
}

std::string FormatDelta(double v, FigureKind kind) {
  if (std::isnan(v)) return "-";
  std::string s = FormatValue(std::fabs(v), kind);
  if (s.find_first_not_of("0.") == std::string::npos) return s;  // rounds to zero
  return (v < 0 ? "-" : "+") + s;
}

}  // namespace

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kBetter:
      return "better";
    case Verdict::kSame:
      return "same";
    case Verdict::kWorse:
      return "worse";
    case Verdict::kChanged:
      return "changed";
    case Verdict::kMissing:
      return "missing";
    case Verdict::kInfo:
      return "info";
    case Verdict::kUnsure:
      return "unsure";
  }
  return "?";
}

bool GlobMatch(const std::string& p, const std::string& t) {
  // Iterative wildcard matching with backtracking to the last '*'.
  size_t pi = 0, ti = 0, star = std::string::npos, mark = 0;
  while (ti < t.size()) {
    if (pi < p.size() && p[pi] == '*') {
      star = pi++;
      mark = ti;
    } else if (pi < p.size() && p[pi] == t[ti]) {
      ++pi;
      ++ti;
    } else if (star != std::string::npos) {
      pi = star + 1;
      ti = ++mark;
    } else {
      return false;
    }
  }
  while (pi < p.size() && p[pi] == '*') ++pi;
  return pi == p.size();
}

bool FigureTraits(const std::string& name, FigureKind* kind, Direction* direction) {
  for (const auto& h : kHeadline) {
    if (name == h.name) {
      *kind = h.kind;
      *direction = h.direction;
      return true;
    }
  }
  // subjects.<name>.error_vicon_m.<stat>, subjects.<name>.frame_sets_with_posture
  if (name.rfind("subjects.", 0) == 0) {
    if (name.find(".error_vicon_m.") != std::string::npos) {
      *kind = FigureKind::kError;
      *direction = Direction::kLower;
      return true;
    }
    if (EndsWith(name, ".frame_sets_with_posture")) {
      *kind = FigureKind::kCount;
      *direction = Direction::kHigher;
      return true;
    }
  }
  // summary.json landmarks.<landmark>.<figure> (docs/RESULTS.md): a landmark
  // found more often, or on its own part, is better; its ring nearer the
  // truth joint too. How often a ring is gated has no better direction (the
  // gate dropping a slid ring is right).
  if (name.rfind("landmarks.", 0) == 0) {
    if (EndsWith(name, ".used_pct") || EndsWith(name, ".on_truth_pct")) {
      *kind = FigureKind::kPercent;
      *direction = Direction::kHigher;
      return true;
    }
    if (EndsWith(name, ".gated_pct")) {
      *kind = FigureKind::kPercent;
      *direction = Direction::kNone;
      return true;
    }
    // The used rings only: "gated_truth_m.median" does not end in ".truth_m.median".
    if (EndsWith(name, ".truth_m.median") || EndsWith(name, ".truth_m.p90")) {
      *kind = FigureKind::kError;
      *direction = Direction::kLower;
      return true;
    }
  }
  // joints.csv: <subject>.<joint>.<column>
  if (EndsWith(name, "_m")) {
    *kind = FigureKind::kError;
    *direction = Direction::kLower;
    return true;
  }
  if (EndsWith(name, ".frames") || EndsWith(name, ".truth_frames")) {
    *kind = FigureKind::kCount;
    *direction = Direction::kHigher;
    return true;
  }
  return false;
}

bool CompareOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(error_tolerance_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(relative_tolerance, 0.0);
  MKPOSE_CHECK_OPTION_GT(alpha, 0.0);
  MKPOSE_CHECK_OPTION_LT(alpha, 1.0);
  for (const std::string& t : tolerances) {
    try {
      ParseTolerance(t);
    } catch (const OptionError& e) {
      if (why != nullptr) *why = e.what();
      return false;
    }
  }
  return true;
}

void CompareOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + "error_tolerance_m", &error_tolerance_m,
         "default absolute tolerance of errors (m)");
  r->Add(prefix + "relative_tolerance", &relative_tolerance,
         "default relative tolerance of counts and percentages (0.1 = 10%)");
  r->Add(prefix + "alpha", &alpha, "sets of runs: the sign test's level");
}

CompareResult CompareResults(const ResultsFolder& base, const ResultsFolder& cand,
                             const CompareOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw OptionError(why);
  CompareResult result;

  // 1. The figures, in a fixed order: headline, per subject, per joint.
  struct Pending {
    std::string name;
    bool per_joint;
    double b, c;
  };
  std::vector<Pending> pending;
  for (const auto& h : kHeadline)
    pending.push_back({h.name, false, base.Figure(h.name), cand.Figure(h.name)});
  std::vector<std::string> subjects;
  for (const auto& kv : base.summary["subjects"].items()) subjects.push_back(kv.first);
  for (const auto& kv : cand.summary["subjects"].items())
    if (std::find(subjects.begin(), subjects.end(), kv.first) == subjects.end())
      subjects.push_back(kv.first);
  for (const std::string& s : subjects) {
    for (const char* stat : {"median", "p90"}) {
      std::string n = "subjects." + s + ".error_vicon_m." + stat;
      pending.push_back({n, false, base.Figure(n), cand.Figure(n)});
    }
    std::string n = "subjects." + s + ".frame_sets_with_posture";
    pending.push_back({n, false, base.Figure(n), cand.Figure(n)});
  }
  // Per landmark, in the order of the base's block then any only the
  // candidate has: primaries' use and side, secondaries' use, gating and ring
  // distance (null figures are skipped below).
  std::vector<std::string> landmarks;
  for (const ResultsFolder* r : {&base, &cand})
    for (const auto& kv : r->summary["landmarks"].items())
      if (std::find(landmarks.begin(), landmarks.end(), kv.first) == landmarks.end())
        landmarks.push_back(kv.first);
  for (const std::string& l : landmarks)
    for (const char* f :
         {"used_pct", "on_truth_pct", "gated_pct", "truth_m.median", "truth_m.p90"}) {
      const std::string n = "landmarks." + l + "." + f;
      pending.push_back({n, false, base.Figure(n), cand.Figure(n)});
    }
  auto joint_value = [](const ResultsFolder& r, const std::string& subject,
                        const std::string& joint, double JointRow::*field) {
    for (const JointRow& j : r.joints)
      if (j.subject == subject && j.joint == joint) return j.*field;
    return static_cast<double>(NAN);
  };
  std::vector<std::pair<std::string, std::string>> joint_keys;
  for (const ResultsFolder* r : {&base, &cand})
    for (const JointRow& j : r->joints)
      if (std::find(joint_keys.begin(), joint_keys.end(),
                    std::make_pair(j.subject, j.joint)) == joint_keys.end())
        joint_keys.emplace_back(j.subject, j.joint);
  const std::pair<const char*, double JointRow::*> kJointColumns[] = {
      {"median_m", &JointRow::median_m},
      {"p90_m", &JointRow::p90_m},
      {"frames", &JointRow::frames},
      {"truth_median_m", &JointRow::truth_median_m}};
  for (const auto& key : joint_keys) {
    for (const auto& col : kJointColumns) {
      pending.push_back({key.first + "." + key.second + "." + col.first, true,
                         joint_value(base, key.first, key.second, col.second),
                         joint_value(cand, key.first, key.second, col.second)});
    }
  }

  // 2. Tolerances: exact name > glob > class > default; the last given wins.
  std::vector<ParsedTolerance> given;
  for (const std::string& t : options.tolerances) given.push_back(ParseTolerance(t));
  for (const ParsedTolerance& t : given) {
    bool known =
        std::find(std::begin(kClasses), std::end(kClasses), t.key) != std::end(kClasses);
    for (const Pending& p : pending) known = known || GlobMatch(t.key, p.name);
    if (!known) {
      std::ostringstream s;
      s << "--tolerance " << t.key << ": no such figure; valid keys are the classes";
      for (const char* c : kClasses) s << ' ' << c;
      s << ", globs like '*.median_m', or these figures:";
      for (const Pending& p : pending) s << "\n  " << p.name;
      throw OptionError(s.str());
    }
  }

  std::vector<std::string> only_base, only_cand;  // figures evaluated in one run only
  for (const Pending& p : pending) {
    FigureComparison f;
    f.name = p.name;
    f.per_joint = p.per_joint;
    FigureTraits(p.name, &f.kind, &f.direction);
    f.baseline = p.b;
    f.candidate = p.c;
    f.delta = p.c - p.b;
    const ParsedTolerance* chosen = nullptr;
    int rank = 0;  // 3 exact, 2 glob, 1 class
    for (const ParsedTolerance& t : given) {
      int r = t.key == p.name                                                      ? 3
              : (t.key.find('*') != std::string::npos && GlobMatch(t.key, p.name)) ? 2
              : t.key == ClassOf(f.kind)                                           ? 1
                                                                                   : 0;
      if (r > 0 && r >= rank) {
        rank = r;
        chosen = &t;
      }
    }
    if (chosen != nullptr) {
      f.informational = chosen->info;
      f.tolerance = chosen->relative ? chosen->value * std::fabs(p.b) : chosen->value;
      f.tolerance_text = chosen->text;
    } else if (f.kind == FigureKind::kTiming) {
      f.informational = true;  // timings depend on the machine and its load
      f.tolerance_text = "info";
    } else if (f.kind == FigureKind::kError) {
      f.tolerance = options.error_tolerance_m;
      f.tolerance_text = FormatDouble(options.error_tolerance_m);
    } else {
      f.tolerance = options.relative_tolerance * std::fabs(p.b);
      f.tolerance_text = FormatDouble(options.relative_tolerance * 100) + "%";
    }
    if (f.informational) f.tolerance_text = "info";

    const bool has_b = !std::isnan(p.b), has_c = !std::isnan(p.c);
    if (!has_b && !has_c) {
      continue;  // evaluated in neither run (no truth, MVS off): nothing to say
    } else if (has_b != has_c) {
      f.verdict = Verdict::kMissing;
      // An error that stops being evaluated means postures stopped coming out.
      f.regression = has_b && f.kind == FigureKind::kError && !f.informational;
    } else {
      // Beyond the tolerance, with a little slack for the %.6f rounding.
      const double slack = 1e-9;
      const bool beyond = std::fabs(f.delta) > f.tolerance + slack;
      if (!beyond) {
        f.verdict = Verdict::kSame;
      } else if (f.direction == Direction::kNone) {
        f.verdict = Verdict::kChanged;
      } else {
        const bool better = f.direction == Direction::kLower ? f.delta < 0 : f.delta > 0;
        f.verdict = better ? Verdict::kBetter : Verdict::kWorse;
      }
      if (f.informational && f.verdict != Verdict::kSame) f.verdict = Verdict::kInfo;
      f.regression = f.verdict == Verdict::kWorse;
    }
    CountVerdict(f.verdict, &result);
    if (f.verdict == Verdict::kMissing) (has_b ? only_base : only_cand).push_back(f.name);
    result.regression = result.regression || f.regression;
    result.figures.push_back(f);
  }

  for (const auto* list : {&only_base, &only_cand}) {
    if (list->empty()) continue;
    std::string w = std::string("evaluated only in the ") +
                    (list == &only_base ? "baseline" : "candidate") + ":";
    for (const std::string& n : *list) w += " " + n;
    result.warnings.push_back(w);
  }

  // 3. Warnings: different sequences or options make the comparison unfair.
  auto seq = [](const ResultsFolder& r) {
    std::string s = r.config.Get("sequence_name");
    if (s.empty() && r.summary["sequence"].is_string())
      s = r.summary["sequence"].AsString();
    return s;
  };
  if (seq(base) != seq(cand)) {
    result.warnings.insert(result.warnings.begin(),
                           "the runs are of different sequences: baseline '" + seq(base) +
                               "', candidate '" + seq(cand) + "'");
  }
  // The same scenario regenerated elsewhere has another path: the name and the
  // number of frame sets say whether it is the same data.
  if (base.Figure("frame_sets") != cand.Figure("frame_sets"))
    result.warnings.push_back("the runs have different numbers of frame sets: " +
                              FormatDouble(base.Figure("frame_sets")) + " vs " +
                              FormatDouble(cand.Figure("frame_sets")));
  if (base.config.Get("until") != cand.config.Get("until"))
    result.warnings.push_back("the runs cover different frame ranges: until " +
                              base.config.Get("until") + " vs " +
                              cand.config.Get("until"));
  auto expected = [&](const std::string& name) {
    for (const std::string& g : options.expected_option_differences)
      if (GlobMatch(g, name)) return true;
    return false;
  };
  std::vector<std::string> diffs;
  for (const auto& kv : base.config.options) {
    if (expected(kv.first)) continue;
    if (!cand.config.HasOption(kv.first))
      diffs.push_back(kv.first + ": " + kv.second + " vs (absent)");
    else if (cand.config.Option(kv.first) != kv.second)
      diffs.push_back(kv.first + ": " + kv.second + " vs " +
                      cand.config.Option(kv.first));
  }
  for (const auto& kv : cand.config.options)
    if (!expected(kv.first) && !base.config.HasOption(kv.first))
      diffs.push_back(kv.first + ": (absent) vs " + kv.second);
  if (!diffs.empty()) {
    std::string w = "the runs differ in " + std::to_string(diffs.size()) +
                    " option(s) not named by --expect-diff (baseline vs candidate):";
    for (const std::string& d : diffs) w += "\n    " + d;
    result.warnings.push_back(w);
  }
  const std::string vb = base.config.Get("mkpose_version"),
                    vc = cand.config.Get("mkpose_version");
  if (vb != vc) result.warnings.push_back("mkpose versions differ: " + vb + " vs " + vc);
  return result;
}

namespace {
// The rows of a compare table: one line per figure from `row`, with a
// separator before the first per-joint figure; then the warnings and the
// verdict line (CompareResult and SetCompareResult alike).
template <typename Result, typename Row>
void WriteTextTable(const Result& r, const Row& row, std::ostringstream* s) {
  bool joints_header = false;
  for (const auto& f : r.figures) {
    if (f.per_joint && !joints_header) {
      *s << "-- per joint (joints.csv)\n";
      joints_header = true;
    }
    *s << row(f);
  }
  for (const std::string& warning : r.warnings) *s << "warning: " << warning << '\n';
  *s << (r.regression ? "REGRESSION: " : "no regression: ") << r.worse << " worse, "
     << r.better << " better, " << r.same << " same, " << r.other << " other\n";
}
}  // namespace

std::string FormatCompareText(const CompareResult& r, const std::string& bl,
                              const std::string& cl) {
  size_t w = 6;
  for (const auto& f : r.figures) w = std::max(w, f.name.size());
  std::ostringstream s;
  char buf[512];
  std::snprintf(buf, sizeof(buf), "%-*s  %14s  %14s  %12s  %10s  %s\n",
                static_cast<int>(w), "figure", bl.substr(0, 14).c_str(),
                cl.substr(0, 14).c_str(), "delta", "tolerance", "verdict");
  s << buf;
  WriteTextTable(
      r,
      [&](const FigureComparison& f) {
        std::snprintf(buf, sizeof(buf), "%-*s  %14s  %14s  %12s  %10s  %s%s\n",
                      static_cast<int>(w), f.name.c_str(),
                      FormatValue(f.baseline, f.kind).c_str(),
                      FormatValue(f.candidate, f.kind).c_str(),
                      FormatDelta(f.delta, f.kind).c_str(), f.tolerance_text.c_str(),
                      VerdictName(f.verdict), f.regression ? "  <-- regression" : "");
        return std::string(buf);
      },
      &s);
  return s.str();
}

std::string FormatCompareMarkdown(const CompareResult& r, const std::string& bl,
                                  const std::string& cl, bool headline_only) {
  std::ostringstream s;
  s << "| figure | " << bl << " | " << cl << " | delta | verdict |\n";
  s << "|---|---:|---:|---:|---|\n";
  for (const auto& f : r.figures) {
    if (LeftOutOfHeadline(f, headline_only)) continue;
    s << "| " << f.name << " | " << FormatValue(f.baseline, f.kind) << " | "
      << FormatValue(f.candidate, f.kind) << " | " << FormatDelta(f.delta, f.kind)
      << " | " << (f.regression ? "**" : "") << VerdictName(f.verdict)
      << (f.regression ? "**" : "") << " |\n";
  }
  if (!r.warnings.empty()) {
    s << '\n';
    for (const std::string& w : r.warnings) s << "> warning: " << w << "\n>\n";
  }
  return s.str();
}

double SignTestP(int better, int worse) {
  const int n = better + worse;
  if (n == 0) return 1;
  const int k = std::min(better, worse);
  // P(X <= k) for X ~ Binomial(n, 1/2): C(n, i) / 2^n term by term, exact in
  // double for the small n of a set of runs (2^-n underflows past n = 1074,
  // where logs take over).
  double tail = 0;
  if (n <= 1000) {
    double term = std::ldexp(1.0, -n);
    for (int i = 0; i <= k; ++i) {
      tail += term;
      term = term * (n - i) / (i + 1);
    }
  } else {
    for (int i = 0; i <= k; ++i)
      tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) -
                       std::lgamma(n - i + 1.0) - n * std::log(2.0));
  }
  return std::min(1.0, 2 * tail);
}

int MinPairsForSignificance(double alpha) {
  int n = 1;
  while (SignTestP(n, 0) >= alpha && n < 1000) ++n;
  return n;
}

namespace {

// A sweep point run on several sequences, DIR/points/<id>: no such folder,
// but DIR/points/<id>-s<k> (sweep.h) hold its runs, named s<k>.
std::vector<std::pair<std::string, std::filesystem::path>> SweepPointRuns(
    const std::filesystem::path& point) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, fs::path>> runs;
  std::error_code ec;
  const std::string prefix = point.filename().string() + "-";
  if (prefix.size() < 2 || fs::exists(point, ec) ||
      !fs::is_directory(point.parent_path(), ec))
    return runs;
  for (const auto& e : fs::directory_iterator(point.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    std::error_code e2;
    if (name.size() > prefix.size() + 1 && name.compare(0, prefix.size(), prefix) == 0 &&
        name[prefix.size()] == 's' && e.is_directory(e2) &&
        fs::exists(e.path() / "summary.json", e2))
      runs.emplace_back(name.substr(prefix.size()), e.path());
  }
  return runs;
}

// "seed2" before "seed10": runs of digits compare as numbers.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      // Without leading zeros the longer run is the larger number.
      size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      i = ie, j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;  // "seed01" and "seed1": any fixed order
}

// The runs of a set by name, in natural order: a sweep point's runs
// (SweepPointRuns), or the sub-folders that hold a summary.json of a folder
// that holds none itself. `others` (optional) gets the sub-folders without
// one (a run that never finished). Empty when `dir` is no set.
std::vector<std::pair<std::string, std::filesystem::path>> ListRuns(
    const std::filesystem::path& dir, std::vector<std::string>* others = nullptr) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, fs::path>> runs = SweepPointRuns(dir);
  std::error_code ec;
  if (runs.empty() && fs::is_directory(dir, ec) &&
      !fs::exists(dir / "summary.json", ec)) {
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code e2;
      if (!it->is_directory(e2)) continue;
      if (fs::exists(it->path() / "summary.json", e2))
        runs.emplace_back(it->path().filename().string(), it->path());
      else if (others != nullptr)
        others->push_back(it->path().filename().string());
    }
    if (ec) throw InputError(dir, "cannot list the folder: " + ec.message());
  }
  if (others != nullptr) std::sort(others->begin(), others->end(), NaturalLess);
  std::sort(runs.begin(), runs.end(),
            [](const auto& a, const auto& b) { return NaturalLess(a.first, b.first); });
  return runs;
}

// ListRuns, but a set must hold a run.
std::vector<std::pair<std::string, std::filesystem::path>> RunsOfSet(
    const std::filesystem::path& dir, std::vector<std::string>* others) {
  auto runs = ListRuns(dir, others);
  if (runs.empty())
    throw InputError(dir,
                     "no results folder in it (a set of runs is a folder of results "
                     "folders, each with its summary.json, or a sweep point run on "
                     "several sequences, DIR/points/<id>)");
  return runs;
}

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

bool IsResultsSet(const std::filesystem::path& dir) { return !ListRuns(dir).empty(); }

SetCompareResult CompareResultSets(const std::filesystem::path& baseline,
                                   const std::filesystem::path& candidate,
                                   const CompareOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw OptionError(why);
  std::vector<std::string> ignored_b, ignored_c;
  const auto runs_b = RunsOfSet(baseline, &ignored_b),
             runs_c = RunsOfSet(candidate, &ignored_c);
  std::vector<std::string> b, c;
  for (const auto& r : runs_b) b.push_back(r.first);
  for (const auto& r : runs_c) c.push_back(r.first);
  std::vector<std::string> only_b, only_c;
  std::set_difference(b.begin(), b.end(), c.begin(), c.end(), std::back_inserter(only_b),
                      NaturalLess);
  std::set_difference(c.begin(), c.end(), b.begin(), b.end(), std::back_inserter(only_c),
                      NaturalLess);
  if (!only_b.empty() || !only_c.empty()) {
    // Named after the set that has the unpaired run.
    const bool in_base = !only_b.empty();
    throw InputError(in_base ? baseline : candidate,
                     "has run(s) " + Joined(in_base ? only_b : only_c) + " that " +
                         (in_base ? candidate : baseline).string() +
                         " does not: the sets pair up by sub-folder name");
  }
  SetCompareResult result;
  result.pairs = b;

  // Each pair as a single comparison, its figures gathered by name in the
  // order they first appear.
  std::vector<SetFigureComparison> figures;
  std::map<std::string, size_t> index;  // figure name -> figures[]
  std::vector<std::pair<std::string, std::vector<std::string>>> warnings;  // text, pairs
  for (size_t k = 0; k < result.pairs.size(); ++k) {
    const std::string& name = result.pairs[k];
    const ResultsFolder rb = ReadResultsFolder(runs_b[k].second, ResultsNeed::kTables);
    const ResultsFolder rc = ReadResultsFolder(runs_c[k].second, ResultsNeed::kTables);
    const CompareResult one = CompareResults(rb, rc, options);
    for (const FigureComparison& f : one.figures) {
      const auto [it, added] = index.emplace(f.name, figures.size());
      if (added) {
        SetFigureComparison g;
        g.name = f.name;
        g.per_joint = f.per_joint;
        g.kind = f.kind;
        g.direction = f.direction;
        g.informational = f.informational;
        g.tolerance_text = f.tolerance_text;
        figures.push_back(g);
      }
      figures[it->second].each.push_back(f);
      figures[it->second].each_pair.push_back(name);
    }
    for (const std::string& w : one.warnings) {
      auto it = std::find_if(warnings.begin(), warnings.end(),
                             [&](const auto& x) { return x.first == w; });
      if (it == warnings.end())
        warnings.push_back({w, {name}});
      else
        it->second.push_back(name);
    }
  }

  for (SetFigureComparison& g : figures) {
    bool missing_regression = false;
    for (const FigureComparison& f : g.each) {
      switch (f.verdict) {
        case Verdict::kMissing:
          ++g.missing;
          missing_regression = missing_regression || f.regression;
          continue;
        case Verdict::kBetter:
          ++g.better;
          break;
        case Verdict::kWorse:
          ++g.worse;
          break;
        case Verdict::kChanged:
          ++g.changed;
          break;
        case Verdict::kInfo:  // informational: its sign still counts
          if (f.direction == Direction::kNone) {
            ++g.changed;
          } else {
            const bool lower = f.delta < 0;
            ++((f.direction == Direction::kLower) == lower ? g.better : g.worse);
          }
          break;
        default:
          ++g.same;
      }
      ++g.pairs;
      g.baseline_mean += f.baseline;
      g.candidate_mean += f.candidate;
    }
    if (g.pairs > 0) {
      g.baseline_mean /= g.pairs;
      g.candidate_mean /= g.pairs;
      g.delta_mean = g.candidate_mean - g.baseline_mean;
    } else {
      g.baseline_mean = g.candidate_mean = g.delta_mean = NAN;
    }
    g.p = SignTestP(g.better, g.worse);
    if (g.missing > 0) {
      g.verdict = Verdict::kMissing;
      g.regression = missing_regression;
    } else if (g.direction == Direction::kNone) {
      g.verdict = g.changed > 0 ? Verdict::kChanged : Verdict::kSame;
    } else if (g.better + g.worse == 0) {
      g.verdict = Verdict::kSame;
    } else if (g.p < options.alpha) {
      g.verdict = g.worse > g.better ? Verdict::kWorse : Verdict::kBetter;
      if (g.informational) g.verdict = Verdict::kInfo;
    } else {
      g.verdict = g.informational ? Verdict::kInfo : Verdict::kUnsure;
    }
    if (g.verdict == Verdict::kWorse) g.regression = true;
    CountVerdict(g.verdict, &result);
    result.regression = result.regression || g.regression;
  }
  result.figures = std::move(figures);

  for (const auto& [dir, names] :
       {std::make_pair(baseline, ignored_b), std::make_pair(candidate, ignored_c)})
    if (!names.empty())
      result.warnings.push_back(
          dir.string() +
          ": sub-folder(s) without summary.json left out: " + Joined(names));
  const int need = MinPairsForSignificance(options.alpha);
  if (static_cast<int>(result.pairs.size()) < need)
    result.warnings.push_back(
        std::to_string(result.pairs.size()) + " pair(s): below " + std::to_string(need) +
        " no split reaches p < " + FormatDouble(options.alpha) +
        ", so no figure can be better or worse, only same or unsure");
  for (const auto& w : warnings)
    result.warnings.push_back((w.second.size() == result.pairs.size()
                                   ? std::string("in every pair")
                                   : "in " + std::to_string(w.second.size()) + " of " +
                                         std::to_string(result.pairs.size()) +
                                         " pairs (" + Joined(w.second) + ")") +
                              ": " + w.first);
  return result;
}

namespace {
// "better/same/worse" pairs; "changed k/n" for a figure with no better way.
std::string SetCounts(const SetFigureComparison& f) {
  if (f.direction == Direction::kNone)
    return "~" + std::to_string(f.changed) + "/" + std::to_string(f.pairs);
  return std::to_string(f.better) + "/" + std::to_string(f.same) + "/" +
         std::to_string(f.worse);
}
}  // namespace

std::string FormatSetCompareText(const SetCompareResult& r, const std::string& bl,
                                 const std::string& cl) {
  size_t w = 6;
  for (const auto& f : r.figures) w = std::max(w, f.name.size());
  std::ostringstream s;
  s << r.pairs.size() << " pairs: " << Joined(r.pairs) << "\n";
  char buf[512];
  std::snprintf(buf, sizeof(buf), "%-*s  %14s  %14s  %12s  %10s  %8s  %s\n",
                static_cast<int>(w), "figure", (bl.substr(0, 9) + " mean").c_str(),
                (cl.substr(0, 9) + " mean").c_str(), "delta", "+/=/-", "p", "verdict");
  s << buf;
  WriteTextTable(
      r,
      [&](const SetFigureComparison& f) {
        std::snprintf(buf, sizeof(buf), "%-*s  %14s  %14s  %12s  %10s  %8s  %s%s\n",
                      static_cast<int>(w), f.name.c_str(),
                      FormatValue(f.baseline_mean, f.kind).c_str(),
                      FormatValue(f.candidate_mean, f.kind).c_str(),
                      FormatDelta(f.delta_mean, f.kind).c_str(), SetCounts(f).c_str(),
                      FormatP(f.p).c_str(), VerdictName(f.verdict),
                      f.regression ? "  <-- regression" : "");
        return std::string(buf);
      },
      &s);
  s << "(+/=/-: pairs better / same / worse beyond tolerance, ~k/n: k of n pairs"
       " changed; p: two-sided sign test)\n";
  return s.str();
}

std::string FormatSetFigurePairs(const SetCompareResult& r,
                                 const std::vector<std::string>& globs,
                                 const std::string& bl, const std::string& cl) {
  std::ostringstream s;
  for (const std::string& g : globs) {
    bool any = false;
    for (const SetFigureComparison& f : r.figures) {
      if (!GlobMatch(g, f.name)) continue;
      any = true;
      size_t w = 4;
      for (const std::string& p : f.each_pair) w = std::max(w, p.size());
      s << "\n"
        << f.name << " by pair (tolerance " << f.tolerance_text << "; "
        << VerdictName(f.verdict) << " over the pairs):\n";
      char buf[256];
      std::snprintf(buf, sizeof(buf), "  %-*s  %14s  %14s  %12s  %s\n",
                    static_cast<int>(w), "pair", bl.substr(0, 14).c_str(),
                    cl.substr(0, 14).c_str(), "delta", "verdict");
      s << buf;
      for (size_t k = 0; k < f.each.size(); ++k) {
        const FigureComparison& e = f.each[k];
        std::snprintf(buf, sizeof(buf), "  %-*s  %14s  %14s  %12s  %s\n",
                      static_cast<int>(w), f.each_pair[k].c_str(),
                      FormatValue(e.baseline, e.kind).c_str(),
                      FormatValue(e.candidate, e.kind).c_str(),
                      FormatDelta(e.delta, e.kind).c_str(), VerdictName(e.verdict));
        s << buf;
      }
    }
    if (!any)
      throw OptionError("--show " + g +
                        ": no figure of the comparison matches it (figures "
                        "are named as in the table, e.g. graph.invalid_kept_pct, "
                        "Worker1.LHand.p90_m, '*.LHand.*')");
  }
  return s.str();
}

std::string FormatSetCompareMarkdown(const SetCompareResult& r, const std::string& bl,
                                     const std::string& cl, bool headline_only) {
  std::ostringstream s;
  s << "| figure | " << bl << " (mean of " << r.pairs.size() << ") | " << cl
    << " (mean) | delta | pairs +/=/- | p | verdict |\n";
  s << "|---|---:|---:|---:|---:|---:|---|\n";
  for (const auto& f : r.figures) {
    if (LeftOutOfHeadline(f, headline_only)) continue;
    s << "| " << f.name << " | " << FormatValue(f.baseline_mean, f.kind) << " | "
      << FormatValue(f.candidate_mean, f.kind) << " | "
      << FormatDelta(f.delta_mean, f.kind) << " | " << SetCounts(f) << " | "
      << FormatP(f.p) << " | " << (f.regression ? "**" : "") << VerdictName(f.verdict)
      << (f.regression ? "**" : "") << " |\n";
  }
  if (!r.warnings.empty()) {
    s << '\n';
    for (const std::string& w : r.warnings) s << "> warning: " << w << "\n>\n";
  }
  return s.str();
}

}  // namespace mkpose
