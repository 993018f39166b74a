#include "mkpose/eval/results_io.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "mkpose/util/error.h"

namespace fs = std::filesystem;

namespace mkpose {

namespace {

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  for (;;) {
    size_t comma = line.find(',', start);
    if (comma == std::string::npos) {
      cells.push_back(line.substr(start));
      return cells;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

int CsvTable::RequireColumn(const std::string& name) const {
  int c = Column(name);
  if (c < 0) throw InputError(file, "no column '" + name + "' in the header");
  return c;
}

double CsvTable::Number(size_t row, int column) const {
  const std::string& cell = rows.at(row).at(static_cast<size_t>(column));
  if (cell.empty()) return NAN;
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0' || errno == ERANGE) {
    throw InputError(file, "line " + std::to_string(row + 2) + " column '" +
                               header[static_cast<size_t>(column)] + "': '" + cell +
                               "' is not a number");
  }
  return v;
}

CsvTable ReadCsv(const fs::path& file) {
  CsvTable t;
  t.file = file;
  if (!fs::exists(file)) throw InputError(file, "missing");
  std::string text = ReadText(file);
  std::istringstream in(text);
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line.empty()) throw InputError(file, "empty header row");
      t.header = SplitCells(line);
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> cells = SplitCells(line);
    if (cells.size() != t.header.size()) {
      throw InputError(file, "line " + std::to_string(line_no) + " has " +
                                 std::to_string(cells.size()) + " cells, the header " +
                                 std::to_string(t.header.size()));
    }
    t.rows.push_back(std::move(cells));
  }
  if (t.header.empty()) throw InputError(file, "empty file (no header row)");
  return t;
}

void WriteCsv(const fs::path& file, const std::vector<std::string>& header,
              const std::vector<std::vector<std::string>>& rows) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(file, "cannot be written");
  auto line = [&](const std::vector<std::string>& cells) {
    for (size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << cells[i];
    out << '\n';
  };
  line(header);
  for (const auto& r : rows) line(r);
  out.flush();
  if (!out) throw InputError(file, "write error");
}

std::string ResultsConfig::Get(const std::string& key) const {
  for (const auto& kv : top)
    if (kv.first == key) return kv.second;
  return "";
}

std::string ResultsConfig::Option(const std::string& name) const {
  for (const auto& kv : options)
    if (kv.first == name) return kv.second;
  return "";
}

bool ResultsConfig::HasOption(const std::string& name) const {
  for (const auto& kv : options)
    if (kv.first == name) return true;
  return false;
}

ResultsConfig ParseResultsConfig(const std::string& text, const fs::path& name) {
  ResultsConfig c;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool in_options = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    bool indented = line[0] == ' ' || line[0] == '\t';
    size_t colon = trimmed.find(": ");
    std::string key, value;
    if (colon == std::string::npos) {
      if (trimmed.back() != ':')
        throw InputError(name, "line " + std::to_string(line_no) +
                                   ": expected 'key: value', got '" + trimmed + "'");
      key = trimmed.substr(0, trimmed.size() - 1);
    } else {
      key = Trim(trimmed.substr(0, colon));
      value = Trim(trimmed.substr(colon + 2));
    }
    if (indented) {
      if (!in_options)
        throw InputError(name, "line " + std::to_string(line_no) +
                                   ": indented line outside the options block");
      c.options.emplace_back(key, value);
    } else {
      in_options = key == "options" && value.empty();
      if (!in_options) c.top.emplace_back(key, value);
    }
  }
  return c;
}

double ResultsFolder::Figure(const std::string& dotted) const {
  const Json* j = FindDotted(summary, dotted);
  // A figure mkpose did not evaluate is absent or null; text or a bool where
  // a number belongs is a damaged file, not "not evaluated".
  if (j != nullptr && (j->is_string() || j->is_bool()))
    throw InputError(dir / "summary.json", "\"" + dotted + "\" is " +
                                               (j->is_string() ? "text" : "a bool") +
                                               ", not a number");
  if (j == nullptr || !j->is_number()) return NAN;
  return j->AsNumber();
}

const Json* FindDotted(const Json& root, const std::string& dotted) {
  const Json* j = &root;
  size_t start = 0;
  for (;;) {
    size_t dot = dotted.find('.', start);
    std::string part = dotted.substr(start, dot == std::string::npos ? dot : dot - start);
    j = j->Find(part);
    if (j == nullptr) return nullptr;
    if (dot == std::string::npos) return j;
    start = dot + 1;
  }
}

std::string FormatFixed6(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  if (std::string(buf) == "-0.000000") return "0.000000";
  return buf;
}

void CheckResultsComplete(const fs::path& dir_in, ResultsNeed need) {
  fs::path dir = dir_in;
  if (dir.filename().empty()) dir = dir.parent_path();  // trailing '/'
  if (EndsWith(dir.filename().string(), ".partial")) {
    throw InputError(dir,
                     "an incomplete results folder (named *.partial: mkpose run "
                     "did not finish); run it again");
  }
  if (!fs::exists(dir)) {
    fs::path partial = dir;
    partial += ".partial";
    if (fs::exists(partial))
      throw InputError(dir, "missing; only the incomplete " + partial.string() +
                                " exists (mkpose run did not finish)");
    throw InputError(dir, "no such results folder");
  }
  if (!fs::is_directory(dir)) throw InputError(dir, "not a directory");
  if (!fs::exists(dir / "summary.json")) {
    throw InputError(dir / "summary.json",
                     "missing: not a complete results folder (mkpose run writes "
                     "summary.json last)");
  }
  std::vector<std::string> required = {"config.yml", "joints.csv"};
  if (need == ResultsNeed::kFull) required.push_back("frames.csv");
  for (const std::string& f : required) {
    if (!fs::exists(dir / f))
      throw InputError(dir / f, "missing: not a complete results folder");
  }
}

bool IsCompleteResults(const fs::path& dir) {
  try {
    CheckResultsComplete(dir, ResultsNeed::kTables);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

namespace {

std::vector<JointRow> ParseJoints(const CsvTable& t) {
  const char* names[] = {"median_m",    "mean_m",         "std_m",        "p90_m",
                         "frames",      "truth_median_m", "truth_mean_m", "truth_std_m",
                         "truth_p90_m", "truth_frames"};
  int subject = t.RequireColumn("subject");
  int joint = t.RequireColumn("joint");
  int cols[10];
  for (int i = 0; i < 10; ++i) cols[i] = t.RequireColumn(names[i]);
  std::vector<JointRow> out;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    JointRow j;
    j.subject = t.rows[r][static_cast<size_t>(subject)];
    j.joint = t.rows[r][static_cast<size_t>(joint)];
    if (j.joint.empty())
      throw InputError(t.file, "line " + std::to_string(r + 2) + ": empty joint name");
    double* fields[10] = {&j.median_m,     &j.mean_m,      &j.std_m,
                          &j.p90_m,        &j.frames,      &j.truth_median_m,
                          &j.truth_mean_m, &j.truth_std_m, &j.truth_p90_m,
                          &j.truth_frames};
    for (int i = 0; i < 10; ++i) *fields[i] = t.Number(r, cols[i]);
    out.push_back(j);
  }
  return out;
}

}  // namespace

ResultsFolder ReadResultsFolder(const fs::path& dir_in, ResultsNeed need) {
  fs::path dir = dir_in;
  if (dir.filename().empty()) dir = dir.parent_path();
  CheckResultsComplete(dir, need);
  ResultsFolder r;
  r.dir = dir;
  r.config = ParseResultsConfig(ReadText(dir / "config.yml"), dir / "config.yml");
  r.summary = ReadJsonFile(dir / "summary.json");
  if (!r.summary.is_object()) throw InputError(dir / "summary.json", "not a JSON object");
  for (const char* key : {"error_vicon_m", "frame_sets"}) {
    if (r.summary.Find(key) == nullptr)
      throw InputError(dir / "summary.json", std::string("no key \"") + key + "\"");
  }
  r.joints = ParseJoints(ReadCsv(dir / "joints.csv"));
  auto optional = [&](const char* name, CsvTable* t, bool* has) {
    if (fs::exists(dir / name)) {
      *t = ReadCsv(dir / name);
      *has = true;
    }
  };
  optional("frames.csv", &r.frames, &r.has_frames);
  optional("latency.csv", &r.latency, &r.has_latency);
  optional("graph.csv", &r.graph, &r.has_graph);
  optional("labels.csv", &r.labels, &r.has_labels);
  if (r.has_frames) {
    // Its first, a middle and its last column: a header cut short lacks them.
    const int frame_set = r.frames.RequireColumn("frame_set");
    r.frames.RequireColumn("subject");
    r.frames.RequireColumn("status");
    r.frames.RequireColumn("ms_total");
    for (size_t row = 0; row < r.frames.rows.size(); ++row) {
      const double f = r.frames.Number(row, frame_set);
      if (!(f >= 0 && std::floor(f) == f))
        throw InputError(r.frames.file,
                         "line " + std::to_string(row + 2) + " column 'frame_set': '" +
                             r.frames.rows[row][static_cast<size_t>(frame_set)] +
                             "' is not a frame set number");
    }
  }
  r.has_views = fs::is_directory(dir / "views");
  return r;
}

}  // namespace mkpose
