#include "mkpose/io/vicon.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "mkpose/io/file_internal.h"
#include "mkpose/util/error.h"

namespace mkpose {

namespace fs = std::filesystem;

namespace {

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    cells.push_back(
        Trim(line.substr(start, comma == std::string::npos ? comma : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

bool ParseReal(const std::string& cell, double* v) {
  const char* b = cell.data();
  const char* e = b + cell.size();
  if (b != e && *b == '+') ++b;  // from_chars takes no '+'
  if (b == e) return false;
  const auto r = std::from_chars(b, e, *v);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(*v);
}

bool ParseInt(const std::string& cell, int64_t* v) {
  const char* b = cell.data();
  const char* e = b + cell.size();
  if (b == e) return false;
  const auto r = std::from_chars(b, e, *v);
  return r.ec == std::errc() && r.ptr == e;
}

}  // namespace

struct SkeletonCsvParser {
  struct Row {
    int64_t frame = 0;
    double host_time = 0;
    std::vector<std::array<Eigen::Vector3d, kNumJoints>> position;
    std::vector<std::array<bool, kNumJoints>> visible;
  };

  fs::path file;
  std::vector<std::string> subjects;
  ViconCalibration calibration;
  std::ifstream in;
  int64_t line_no = 0;
  bool eof = false;
  bool blank_seen = false;
  bool unterminated = false;  // the last line read had no line end (the file's last)
  size_t row_cells = 0;       // the 'Frame,Sub Frame,X,Y,Z,...' row's cells
  int64_t blank_line = 0;
  int64_t last_frame = 0;
  int64_t frames = 0;
  double rate_hz = 0;  // as the CSV says
  // column[subject][joint]: index of the X cell, -1 when the joint is absent.
  std::vector<std::array<int, kNumJoints>> column;

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(file, "line " + std::to_string(line_no) + ": " + what);
  }

  bool GetLine(std::string* line) {
    if (!std::getline(in, *line)) {
      if (in.bad()) throw InputError(file, "read error");
      return false;
    }
    ++line_no;
    unterminated = in.eof();
    if (!line->empty() && line->back() == '\r') line->pop_back();
    return true;
  }

  void HeaderLine(std::string* line, const char* what) {
    if (!GetLine(line))
      throw InputError(file, std::string("truncated header: no ") + what);
  }

  void Open(const fs::path& csv, const std::vector<std::string>& s,
            const ViconCalibration& c) {
    file = csv;
    subjects = s;
    calibration = c;
    internal::RequireRegularFile(file);
    in.open(file, std::ios::binary);
    if (!in) throw InputError(file, "cannot be opened");
    std::string line;
    HeaderLine(&line, "'Trajectories' line");
    if (line.size() >= 3 && static_cast<unsigned char>(line[0]) == 0xEF &&
        static_cast<unsigned char>(line[1]) == 0xBB &&
        static_cast<unsigned char>(line[2]) == 0xBF)
      line.erase(0, 3);  // UTF-8 byte order mark
    if (SplitCells(line)[0] != "Trajectories")
      Fail("expected 'Trajectories' (a Vicon Nexus trajectory export)");
    HeaderLine(&line, "rate line");
    if (!ParseReal(SplitCells(line)[0], &rate_hz) || !(rate_hz > 0))
      Fail("expected the sample rate in Hz");
    if (std::abs(rate_hz - calibration.rate_hz) > 1e-6 * calibration.rate_hz)
      Fail("rate " + SplitCells(line)[0] +
           " Hz differs from rate_hz of calibration/vicon.yml");
    HeaderLine(&line, "names row");
    const std::vector<std::string> names = SplitCells(line);
    column.assign(subjects.size(), {});
    for (auto& c : column) c.fill(-1);
    bool any = false;
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i].empty()) continue;
      if (i < 2 || (i - 2) % 3 != 0)
        Fail("names row has '" + names[i] + "' in column " + std::to_string(i + 1) +
             "; names stand every third cell from the third");
      const size_t colon = names[i].find(':');
      if (colon == std::string::npos)
        Fail("names row: '" + names[i] + "' is not Subject:Joint");
      const std::string subject = names[i].substr(0, colon);
      const int joint = JointFromName(names[i].substr(colon + 1));
      for (size_t s = 0; s < subjects.size(); ++s) {
        if (subjects[s] != subject || joint < 0) continue;
        if (column[s][joint] >= 0) Fail("names row lists " + names[i] + " twice");
        column[s][joint] = static_cast<int>(i);
        any = true;
      }
    }
    if (!any && !subjects.empty())
      Fail("names row has no joint of the sequence's subjects (" + subjects[0] + "...)");
    // datasets/FORMAT.md: a listed subject with no joint at all is an error
    // (a misspelt name, or subjects in the wrong order, would go unscored).
    for (size_t s = 0; s < subjects.size(); ++s) {
      bool has_joint = false;
      for (int c : column[s]) has_joint = has_joint || c >= 0;
      if (!has_joint)
        Fail("names row has no joint of subject '" + subjects[s] +
             "' (sequence.yml's subjects must be the CSV's names)");
    }
    HeaderLine(&line, "'Frame,Sub Frame,X,Y,Z' row");
    const std::vector<std::string> axes = SplitCells(line);
    if (axes.size() < 2 || axes[0] != "Frame")
      Fail("expected 'Frame,Sub Frame,X,Y,Z,...'");
    row_cells = axes.size();
    HeaderLine(&line, "units row");
    for (const std::string& u : SplitCells(line))
      if (!u.empty() && u != "mm") Fail("unit '" + u + "' is not mm");
  }

  // The next data row, false at the end; throws InputError on a bad row.
  bool ReadRow(Row* row) {
    std::string line;
    while (true) {
      if (eof || !GetLine(&line)) {
        eof = true;
        return false;
      }
      if (Trim(line).empty() || Trim(line).find_first_not_of(',') == std::string::npos) {
        if (!blank_seen) blank_line = line_no;
        blank_seen = true;
        continue;
      }
      break;
    }
    if (blank_seen)
      Fail("data after the blank line " + std::to_string(blank_line) +
           " (only trailing blank lines are allowed)");
    const std::vector<std::string> cells = SplitCells(line);
    // A data row is as wide as the 'Frame,Sub Frame,X,Y,Z' row. A cell
    // beyond it that holds something shifted every column before it (a
    // decimal comma, a cell too many). A shorter row is read with its missing
    // trailing cells empty, as the names row may leave them out, unless it is
    // the file's last line and has no line end: a file cut short.
    for (size_t i = row_cells; i < cells.size(); ++i)
      if (!Trim(cells[i]).empty())
        Fail(
            "has " + std::to_string(cells.size()) + " cells, more than the " +
            std::to_string(row_cells) +
            " of the 'Frame,Sub Frame,X,Y,Z' row (a decimal comma, or a cell too many?)");
    if (unterminated && cells.size() < row_cells)
      Fail("truncated: the last row has " + std::to_string(cells.size()) + " of its " +
           std::to_string(row_cells) + " cells and no line end");
    int64_t frame = 0;
    if (!ParseInt(cells[0], &frame) || frame < 1)
      Fail("frame number '" + internal::Printable(cells[0], 40) +
           "' is not an integer >= 1");
    if (frame <= last_frame)
      Fail("frame " + std::to_string(frame) + " does not follow frame " +
           std::to_string(last_frame));
    last_frame = frame;
    ++frames;
    row->frame = frame;
    row->host_time =
        calibration.first_frame_host_time + (frame - 1) / calibration.rate_hz;
    row->position.resize(subjects.size());
    row->visible.resize(subjects.size());
    for (size_t s = 0; s < subjects.size(); ++s) {
      for (int j = 0; j < kNumJoints; ++j) {
        row->visible[s][j] = false;
        const int c = column[s][j];
        if (c < 0) continue;
        int empty = 0;
        Eigen::Vector3d p_mm;
        for (int a = 0; a < 3; ++a) {
          const size_t i = static_cast<size_t>(c + a);
          // Trailing empty cells may be left out.
          if (i >= cells.size() || cells[i].empty()) {
            ++empty;
            continue;
          }
          if (!ParseReal(cells[i], &p_mm[a]))
            Fail("column " + std::to_string(i + 1) + ": '" +
                 internal::Printable(cells[i], 40) + "' is not a number");
        }
        if (empty == 3) continue;  // joint not seen in this frame
        if (empty != 0)
          Fail(subjects[s] + ":" + JointName(j) + " has only some of its X, Y, Z cells");
        row->position[s][j] = calibration.world_from_vicon * (p_mm / 1000.0);
        row->visible[s][j] = true;
      }
    }
    return true;
  }
};

struct SkeletonReader::Impl {
  SkeletonCsvParser parser;
  SkeletonCsvParser::Row a, b;  // a older than b; consecutive rows of the file
  bool have_a = false, have_b = false;
  double last_request = -std::numeric_limits<double>::infinity();
};

SkeletonReader::SkeletonReader(const fs::path& csv,
                               const std::vector<std::string>& subjects,
                               const ViconCalibration& calibration)
    : impl_(std::make_unique<Impl>()) {
  impl_->parser.Open(csv, subjects, calibration);
}

SkeletonReader::~SkeletonReader() = default;

int64_t SkeletonReader::frames_read() const { return impl_->parser.frames; }

bool SkeletonReader::HasJoint(int subject, int joint) const {
  return impl_->parser.column.at(subject).at(joint) >= 0;
}

SkeletonSample SkeletonReader::Sample(double host_time) {
  Impl& m = *impl_;
  if (host_time < m.last_request)
    throw std::logic_error("SkeletonReader::Sample: host times must not decrease");
  m.last_request = host_time;
  // Advance until b is the first row at or after host_time (or the file ends).
  while (!(m.have_b && m.b.host_time >= host_time)) {
    SkeletonCsvParser::Row next;
    if (!m.parser.ReadRow(&next)) break;
    if (m.have_b) {
      std::swap(m.a, m.b);
      m.have_a = true;
    }
    m.b = std::move(next);
    m.have_b = true;
  }
  const size_t n = m.parser.subjects.size();
  SkeletonSample out;
  out.host_time = host_time;
  out.position.assign(n, {});
  out.visible.assign(n, {});
  for (auto& p : out.position) p.fill(Eigen::Vector3d::Zero());
  for (auto& v : out.visible) v.fill(false);
  const SkeletonCsvParser::Row* exact = nullptr;
  if (m.have_b && m.b.host_time == host_time) exact = &m.b;
  if (exact != nullptr) {
    out.position = exact->position;
    out.visible = exact->visible;
    return out;
  }
  // Interpolate only between consecutive frames: a missing row is a gap.
  if (!m.have_a || !m.have_b ||
      !(m.a.host_time < host_time && host_time < m.b.host_time) ||
      m.b.frame != m.a.frame + 1)
    return out;
  const double w = (host_time - m.a.host_time) / (m.b.host_time - m.a.host_time);
  for (size_t s = 0; s < n; ++s)
    for (int j = 0; j < kNumJoints; ++j) {
      if (!m.a.visible[s][j] || !m.b.visible[s][j]) continue;
      out.position[s][j] = (1 - w) * m.a.position[s][j] + w * m.b.position[s][j];
      out.visible[s][j] = true;
    }
  return out;
}

ViconSummary ScanSkeletonCsv(const fs::path& csv,
                             const std::vector<std::string>& subjects,
                             const ViconCalibration& calibration) {
  SkeletonCsvParser p;
  p.Open(csv, subjects, calibration);
  ViconSummary s;
  s.rate_hz = p.rate_hz;
  s.joint_present.assign(subjects.size(), {});
  s.joint_seen_frames.assign(subjects.size(), {});
  for (size_t i = 0; i < subjects.size(); ++i) {
    for (int j = 0; j < kNumJoints; ++j) s.joint_present[i][j] = p.column[i][j] >= 0;
    s.joint_seen_frames[i].fill(0);
  }
  SkeletonCsvParser::Row row;
  while (p.ReadRow(&row)) {
    if (s.frames == 0) {
      s.first_frame = row.frame;
      s.first_host_time = row.host_time;
    }
    ++s.frames;
    s.last_frame = row.frame;
    s.last_host_time = row.host_time;
    for (size_t i = 0; i < subjects.size(); ++i)
      for (int j = 0; j < kNumJoints; ++j) s.joint_seen_frames[i][j] += row.visible[i][j];
  }
  return s;
}

struct SkeletonWriter::Impl {
  fs::path file;
  std::FILE* f = nullptr;
  std::vector<std::string> subjects;
  Eigen::Isometry3d vicon_from_world;
  int64_t frame = 0;

  void Check(bool ok) {
    if (!ok) throw InputError(file, "write failed (disk full?)");
  }
};

SkeletonWriter::SkeletonWriter(const fs::path& csv,
                               const std::vector<std::string>& subjects,
                               const ViconCalibration& calibration)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.file = csv;
  m.subjects = subjects;
  m.vicon_from_world = calibration.world_from_vicon.inverse();
  m.f = std::fopen(csv.c_str(), "wb");
  if (m.f == nullptr) throw InputError(csv, "cannot be written");
  std::string header = "Trajectories\n";
  char rate[64];
  std::snprintf(rate, sizeof(rate), "%.17g\n", calibration.rate_hz);
  header += rate;
  std::string names = ",", axes = "Frame,Sub Frame", units = ",";
  for (const std::string& s : subjects)
    for (int j = 0; j < kNumJoints; ++j) {
      names += "," + s + ":" + JointName(j) + ",,";
      axes += ",X,Y,Z";
      units += ",mm,mm,mm";
    }
  header += names + "\n" + axes + "\n" + units + "\n";
  m.Check(std::fputs(header.c_str(), m.f) >= 0);
}

SkeletonWriter::~SkeletonWriter() {
  if (impl_->f != nullptr) std::fclose(impl_->f);
}

void SkeletonWriter::Add(const SkeletonSample& sample) {
  Impl& m = *impl_;
  if (m.f == nullptr) throw std::logic_error("SkeletonWriter::Add after Close");
  std::string line = std::to_string(++m.frame) + ",0";
  char buf[128];
  for (size_t s = 0; s < m.subjects.size(); ++s)
    for (int j = 0; j < kNumJoints; ++j) {
      const bool visible = s < sample.visible.size() && sample.visible[s][j];
      if (!visible) {
        line += ",,,";
        continue;
      }
      const Eigen::Vector3d p_mm = m.vicon_from_world * sample.position[s][j] * 1000.0;
      std::snprintf(buf, sizeof(buf), ",%.4f,%.4f,%.4f", p_mm.x(), p_mm.y(), p_mm.z());
      line += buf;
    }
  line += '\n';
  m.Check(std::fputs(line.c_str(), m.f) >= 0);
}

void SkeletonWriter::Close() {
  Impl& m = *impl_;
  if (m.f == nullptr) return;
  const bool ok = std::fclose(m.f) == 0;
  m.f = nullptr;
  m.Check(ok);
}

}  // namespace mkpose
