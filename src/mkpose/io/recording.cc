#include "mkpose/io/recording.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <system_error>

#include "mkpose/io/file_internal.h"
#include "mkpose/io/pnm.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

namespace fs = std::filesystem;

namespace {
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsAlnum(char c) {
  return IsDigit(c) || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}
}  // namespace

bool ParseFrameFileName(const std::string& name, FrameFileName* out) {
  // <kind>-<host_time>-<dev_ts>.<ext>; kind one letter, host_time digits with
  // an optional fraction, dev_ts a decimal uint32, ext letters and digits.
  const size_t n = name.size();
  if (n < 7 ||
      !((name[0] >= 'a' && name[0] <= 'z') || (name[0] >= 'A' && name[0] <= 'Z')) ||
      name[1] != '-')
    return false;
  size_t i = 2;
  const size_t host_begin = i;
  while (i < n && IsDigit(name[i])) ++i;
  if (i == host_begin) return false;
  if (i < n && name[i] == '.') {
    ++i;
    while (i < n && IsDigit(name[i])) ++i;
  }
  const size_t host_end = i;
  if (i >= n || name[i] != '-') return false;
  ++i;
  const size_t dev_begin = i;
  while (i < n && IsDigit(name[i])) ++i;
  const size_t dev_end = i;
  if (dev_end == dev_begin || dev_end - dev_begin > 10) return false;
  if (i >= n || name[i] != '.') return false;
  ++i;
  if (i >= n) return false;
  for (size_t j = i; j < n; ++j)
    if (!IsAlnum(name[j])) return false;
  double host = 0;
  const auto h = std::from_chars(name.data() + host_begin, name.data() + host_end, host);
  if (h.ec != std::errc() || h.ptr != name.data() + host_end || !std::isfinite(host))
    return false;
  uint64_t dev = 0;
  const auto d = std::from_chars(name.data() + dev_begin, name.data() + dev_end, dev);
  if (d.ec != std::errc() || dev > std::numeric_limits<uint32_t>::max()) return false;
  out->kind = name[0];
  out->host_time = host;
  out->dev_ts = static_cast<uint32_t>(dev);
  out->file_name = name;
  return true;
}

std::string FormatFrameFileName(char kind, double host_time, uint32_t dev_ts,
                                const char* ext) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%c-%f-%u.%s", kind, host_time,
                static_cast<unsigned>(dev_ts), ext);
  return buf;
}

double DeviceClock::Seconds(uint32_t dev_ts) {
  if (!started_) {
    started_ = true;
    last_ = dev_ts;
    ticks_ = 0;
  }
  // The signed difference of two uint32 readings is right across a wrap and
  // for the small backward steps between a Kinect's depth and colour frames,
  // as long as consecutive readings are less than 2^31 ticks (35.8 s) apart.
  ticks_ += static_cast<int32_t>(dev_ts - last_);
  last_ = dev_ts;
  return static_cast<double>(ticks_) / kDeviceClockHz;
}

bool FrameSetReaderOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(max_offset_s, 0.0);
  MKPOSE_CHECK_OPTION_LE(max_offset_s, 1.0);
  MKPOSE_CHECK_OPTION_GE(max_color_offset_s, 0.0);
  MKPOSE_CHECK_OPTION_LE(max_color_offset_s, 1.0);
  return true;
}

void FrameSetReaderOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + "max_offset_s", &max_offset_s,
         "a Kinect's depth frame joins a frame set within this time (s) of the set's "
         "anchor");
  r->Add(prefix + "max_color_offset_s", &max_color_offset_s,
         "the colour frame nearest to a depth frame is used within this time (s)");
  r->Add(prefix + "read_color", &read_color, "read the colour frames");
  r->Add(prefix + "read_truth_labels", &read_truth_labels,
         "read truth/kinect<k>/l-*.pgm label images (synthetic sequences)");
}

std::string LabelFileName(const std::string& depth_file_name) {
  const size_t dot = depth_file_name.rfind('.');
  return "l" +
         depth_file_name.substr(1,
                                dot == std::string::npos ? std::string::npos : dot - 1) +
         ".pgm";
}

namespace {

struct Entry {
  double host_time = 0;
  double device_s = 0;
  std::string name;
};

// One Kinect's INDEX.txt, read line by line into short queues of pending depth
// and colour entries.
struct Stream {
  int kinect = 0;
  fs::path dir, index_path;
  std::ifstream in;
  int64_t line_no = 0;
  bool eof = false;
  double last_time = -std::numeric_limits<double>::infinity();
  int64_t last_line = 0;
  DeviceClock clock;
  char color_kind = 'b';
  int64_t ignored = 0;
  std::deque<Entry> depth, color;

  void Open(const fs::path& sequence_dir, const SequenceInfo& info, int k) {
    kinect = k;
    dir = sequence_dir / ("kinect" + std::to_string(k));
    index_path = dir / "INDEX.txt";
    color_kind = info.color_encoding == ColorEncoding::kBayerGrbg ? 'b' : 'r';
    internal::RequireRegularFile(index_path);
    in.open(index_path);
    if (!in) throw InputError(index_path, "cannot be opened");
  }

  // Colour entries that no pending or future depth frame can be nearest to:
  // c0 goes when c1 <= every depth time still to come.
  void PruneColor() {
    const double lower = depth.empty() ? last_time : depth.front().host_time;
    while (color.size() >= 2 && color[1].host_time <= lower) color.pop_front();
  }

  // Reads one line; false at the end of INDEX.txt.
  bool ReadLine() {
    if (eof) return false;
    std::string line;
    if (!std::getline(in, line)) {
      if (in.bad()) throw InputError(index_path, "read error");
      eof = true;
      return false;
    }
    ++line_no;
    while (!line.empty() &&
           (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
      line.pop_back();
    size_t start = 0;
    while (start < line.size() && (line[start] == ' ' || line[start] == '\t')) ++start;
    if (start > 0) line.erase(0, start);
    if (line.empty()) return true;
    FrameFileName f;
    if (!ParseFrameFileName(line, &f))
      throw InputError(index_path,
                       "line " + std::to_string(line_no) + ": '" +
                           internal::Printable(line) +
                           "' is not a <kind>-<host_time>-<dev_ts>.<ext> file name");
    if (f.kind != 'd' && f.kind != color_kind) {  // a-*.dump and others
      ++ignored;
      return true;
    }
    if (f.host_time < last_time) {
      char buf[160];
      std::snprintf(
          buf, sizeof(buf),
          "line %lld: host time %.6f is earlier than %.6f on line %lld (INDEX.txt "
          "lists frames in capture order)",
          static_cast<long long>(line_no), f.host_time, last_time,
          static_cast<long long>(last_line));
      throw InputError(index_path, buf);
    }
    const std::string why = internal::NotARegularFile(dir / line);
    if (why == "file not found")
      throw InputError(index_path, "line " + std::to_string(line_no) + ": names " + line +
                                       ", which is not in " + dir.string());
    if (!why.empty())
      throw InputError(index_path, "line " + std::to_string(line_no) + ": names " + line +
                                       ", which " + why);
    last_time = f.host_time;
    last_line = line_no;
    Entry e{f.host_time, clock.Seconds(f.dev_ts), line};
    if (f.kind == 'd') {
      depth.push_back(std::move(e));
    } else {
      color.push_back(std::move(e));
    }
    PruneColor();
    return true;
  }

  void EnsureDepth() {
    while (depth.empty() && ReadLine()) {
    }
  }
  // Reads until every colour entry within `window` after t is known.
  void EnsureColorAround(double t, double window) {
    while (!eof && !(last_time > t + window) && ReadLine()) {
    }
  }
};

fs::path LabelPath(const fs::path& sequence_dir, int kinect,
                   const std::string& depth_name) {
  return sequence_dir / "truth" / ("kinect" + std::to_string(kinect)) /
         LabelFileName(depth_name);
}

// 1 when label v is not 0 or 16 * subject + segment below `limit` (16 *
// subjects): branch-free, so the whole-image pass vectorises.
inline unsigned BadLabel(uint8_t v, unsigned limit) {
  return static_cast<unsigned>(v >= limit) |
         (static_cast<unsigned>((v & 15) == 0) & static_cast<unsigned>(v != 0));
}

// A truth label image (FORMAT.md): 0, or 16 * subject_index + segment with a
// segment 1..15 of one of the sequence's subjects. Anything else would be
// scored as some other subject's or no segment, silently.

ImageU8 ReadTruthLabels(const fs::path& file, const SequenceInfo& info) {
  ImageU8 labels = ReadPgm8(file, info.depth_width, info.depth_height);
  const int subjects = static_cast<int>(info.subjects.size());
  // Branch-free over the image first (the loop vectorises), then the first
  // bad pixel is looked for only when there is one.
  const unsigned limit = 16u * static_cast<unsigned>(subjects);
  unsigned bad = 0;
  for (const uint8_t v : labels.data) bad |= BadLabel(v, limit);
  if (bad == 0) return labels;
  for (size_t i = 0; i < labels.data.size(); ++i) {
    const int v = labels.data[i];
    if (BadLabel(labels.data[i], limit))
      throw InputError(file, "pixel (" + std::to_string(i % labels.width) + ", " +
                                 std::to_string(i / labels.width) + ") has label " +
                                 std::to_string(v) +
                                 ", not 0 or 16 * subject + segment " +
                                 "(segment 1..15, " + std::to_string(subjects) +
                                 " subject" + (subjects == 1 ? "" : "s") + ")");
  }
  return labels;
}

ImageU16 ReadDepth(const fs::path& file, const SequenceInfo& info) {
  return info.depth_encoding == DepthEncoding::kRaw11Pgm
             ? ReadRawDepthPgm(file, info.depth_width, info.depth_height)
             : ReadRawDepthPacked(file, info.depth_width, info.depth_height);
}

ImageU8 ReadColor(const fs::path& file, const SequenceInfo& info) {
  return info.color_encoding == ColorEncoding::kBayerGrbg
             ? ReadPgm8(file, info.color_width, info.color_height)
             : ReadPpm(file, info.color_width, info.color_height);
}

}  // namespace

struct FrameSetReader::Impl {
  fs::path sequence_dir;
  SequenceInfo info;
  FrameSetReaderOptions options;
  std::vector<Stream> streams;
  int next_index = 0;
  double last_time = -std::numeric_limits<double>::infinity();  // the last set's

  void ReadView(Stream& s, const Entry& d, KinectFrame* view) {
    view->has_depth = true;
    view->depth_host_time = d.host_time;
    view->depth_device_s = d.device_s;
    view->depth_file = s.dir / d.name;
    view->raw_depth = ReadDepth(view->depth_file, info);
    if (options.read_truth_labels)
      view->truth_labels =
          ReadTruthLabels(LabelPath(sequence_dir, s.kinect, d.name), info);
    s.EnsureColorAround(d.host_time, options.max_color_offset_s);
    // Nearest colour frame in host time; the earlier one on a tie.
    int best = -1;
    double best_dt = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < s.color.size(); ++i) {
      const double dt = std::abs(s.color[i].host_time - d.host_time);
      if (dt < best_dt) {
        best_dt = dt;
        best = static_cast<int>(i);
      }
    }
    if (best < 0 || best_dt > options.max_color_offset_s) return;
    // Later depth frames cannot be nearer to an older colour frame than this one.
    for (int i = 0; i < best; ++i) s.color.pop_front();
    const Entry& c = s.color.front();
    view->has_color = true;
    view->color_host_time = c.host_time;
    view->color_file = s.dir / c.name;
    view->color_encoding = info.color_encoding;
    if (options.read_color) view->color = ReadColor(view->color_file, info);
  }
};

FrameSetReader::FrameSetReader(const fs::path& sequence_dir, const SequenceInfo& info,
                               const FrameSetReaderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw OptionError("FrameSetReaderOptions: " + why);
  impl_->sequence_dir = sequence_dir;
  impl_->info = info;
  impl_->options = options;
  if (info.foreground_only)
    throw InputError(sequence_dir / "sequence.yml",
                     "is a foreground-only sequence: it has no Kinect recordings");
  impl_->streams.resize(info.kinects);
  for (int k = 0; k < info.kinects; ++k) {
    Stream& s = impl_->streams[k];
    s.kinect = k;
    s.dir = sequence_dir / ("kinect" + std::to_string(k));
    s.index_path = s.dir / "INDEX.txt";
    s.color_kind = info.color_encoding == ColorEncoding::kBayerGrbg ? 'b' : 'r';
    internal::RequireRegularFile(s.index_path);
    s.in.open(s.index_path);
    if (!s.in) throw InputError(s.index_path, "cannot be opened");
  }
}

FrameSetReader::~FrameSetReader() = default;

bool FrameSetReader::Next(FrameSet* set) {
  Impl& m = *impl_;
  // The anchor is the earliest pending depth frame over all Kinects; each
  // Kinect's earliest pending depth frame (its nearest to the anchor, since
  // none is earlier) joins when within max_offset_s of it (datasets/FORMAT.md).
  double anchor = std::numeric_limits<double>::infinity();
  for (Stream& s : m.streams) {
    s.EnsureDepth();
    // A recording without a single depth frame is not one (mkpose info says
    // the same); one that ends early only leaves its Kinect out from then on.
    if (m.next_index == 0 && s.depth.empty())
      throw InputError(s.index_path, "has no depth frames");
    if (!s.depth.empty()) anchor = std::min(anchor, s.depth.front().host_time);
  }
  if (!std::isfinite(anchor)) return false;
  set->index = m.next_index++;
  set->views.assign(m.streams.size(), KinectFrame());
  double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int count = 0;
  for (Stream& s : m.streams) {
    KinectFrame& view = set->views[s.kinect];
    view.kinect = s.kinect;
    view.color_encoding = m.info.color_encoding;
    if (s.depth.empty() || s.depth.front().host_time - anchor > m.options.max_offset_s)
      continue;
    const Entry d = s.depth.front();
    // Popped only after its colour is chosen: PruneColor keeps colour frames
    // around the earliest pending depth frame.
    m.ReadView(s, d, &view);
    s.depth.pop_front();
    s.PruneColor();
    sum += d.host_time;
    lo = std::min(lo, d.host_time);
    hi = std::max(hi, d.host_time);
    ++count;
  }
  // The mean of its depth frames, but never before the previous set's time: a
  // Kinect's next frame inside a set's window (two equal host times, which
  // FORMAT.md allows, or a jittered frame) makes a set of its own whose mean
  // can be earlier than the window's, and the Vicon and truth are sampled in
  // time order.
  set->host_time = std::max(sum / count, m.last_time);
  m.last_time = set->host_time;
  set->time_spread_s = hi - lo;
  return true;
}

RecordingSummary ScanRecording(const fs::path& sequence_dir, const SequenceInfo& info,
                               int kinect, bool read_images, bool read_truth_labels) {
  Stream s;
  s.Open(sequence_dir, info, kinect);
  RecordingSummary out;
  auto add = [](StreamSummary* st, const Entry& e) {
    if (st->frames == 0) st->first_host_time = e.host_time;
    st->last_host_time = e.host_time;
    ++st->frames;
  };
  while (s.ReadLine()) {
    for (const Entry& e : s.depth) {
      add(&out.depth, e);
      if (read_images) ReadDepth(s.dir / e.name, info);
      if (read_truth_labels) {
        ReadTruthLabels(LabelPath(sequence_dir, kinect, e.name), info);
        ++out.truth_labels;
      }
    }
    for (const Entry& e : s.color) {
      add(&out.color, e);
      if (read_images) ReadColor(s.dir / e.name, info);
    }
    s.depth.clear();
    s.color.clear();
  }
  out.ignored_entries = s.ignored;
  return out;
}

}  // namespace mkpose
