// mkpose info SEQUENCE: reads every file of a sequence once, as the pipeline
// would, and prints what is in it. Any bad file throws InputError (exit 1).
#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "mkpose/exe/command.h"
#include "mkpose/geometry/body.h"
#include "mkpose/io/pcd.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/sequence.h"
#include "mkpose/io/vicon.h"
#include "mkpose/util/error.h"
#include "mkpose/util/stats.h"

namespace mkpose {

namespace fs = std::filesystem;

namespace {

const char kUsage[] =
    "usage: mkpose info SEQUENCE\n"
    "\n"
    "Validates a sequence (datasets/FORMAT.md) and summarises it: every INDEX.txt\n"
    "entry must exist and decode at sequence.yml's sizes, every calibration must be\n"
    "complete and the Vicon CSV must parse. Prints the Kinects, frames per stream\n"
    "with rate and time span, frame sets and their time spread, Vicon frames and\n"
    "rate, subjects and joints, calibration RMS figures and encodings. For a\n"
    "foreground-only sequence: clouds, points per cloud, time span and Vicon.\n"
    "Exit 0 when valid, 1 with a message naming the file on bad input.\n";

// The summary is collected and printed only once the whole sequence is valid.
std::string g_out;
__attribute__((format(printf, 1, 2))) void Out(const char* format, ...) {
  char buf[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  g_out += buf;
}

void PrintSpan(const char* what, const StreamSummary& s) {
  Out("  %-7s %6lld frames  %7.3f Hz  %.6f .. %.6f (%.3f s)\n", what,
      static_cast<long long>(s.frames), s.rate_hz(), s.first_host_time, s.last_host_time,
      s.last_host_time - s.first_host_time);
}

// Vicon and truth joints; `frame_times` are the frame sets' (or clouds') times.
void PrintSkeleton(const char* label, const fs::path& csv, const SequenceInfo& info,
                   const ViconCalibration& vicon,
                   const std::vector<double>& frame_times) {
  const ViconSummary v = ScanSkeletonCsv(csv, info.subjects, vicon);
  Out("%s %s\n", label, csv.string().c_str());
  Out("  %lld frames (%lld..%lld) at %g Hz, %.6f .. %.6f (%.3f s)\n",
      static_cast<long long>(v.frames), static_cast<long long>(v.first_frame),
      static_cast<long long>(v.last_frame), v.rate_hz, v.first_host_time,
      v.last_host_time, v.last_host_time - v.first_host_time);
  int64_t inside = 0;
  for (double t : frame_times)
    inside += v.frames > 0 && t >= v.first_host_time && t <= v.last_host_time;
  Out("  %lld of %zu frame sets inside its span\n", static_cast<long long>(inside),
      frame_times.size());
  for (size_t s = 0; s < info.subjects.size(); ++s) {
    std::string present, missing, gaps;
    int n = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      if (!v.joint_present[s][j]) {
        missing += std::string(missing.empty() ? "" : " ") + JointName(j);
        continue;
      }
      ++n;
      if (v.joint_seen_frames[s][j] < v.frames)
        gaps += std::string(gaps.empty() ? "" : ", ") + JointName(j) + " " +
                std::to_string(v.frames - v.joint_seen_frames[s][j]);
    }
    Out("  subject %zu %s: %d of %d joints%s%s\n", s, info.subjects[s].c_str(), n,
        kNumJoints, missing.empty() ? "" : (", missing: " + missing).c_str(),
        gaps.empty() ? "" : ("; frames unseen: " + gaps).c_str());
  }
}

void PrintSpread(const StreamingStats& spread) {
  if (spread.count() == 0) return;
  Out("  time spread median %.1f ms, max %.1f ms\n", 1e3 * spread.Quantile(0.5),
      1e3 * spread.max());
}

int InfoRaw(const fs::path& dir, const SequenceInfo& info) {
  Out("encodings  depth %s %dx%d, colour %s %dx%d\n", ToString(info.depth_encoding),
      info.depth_width, info.depth_height, ToString(info.color_encoding),
      info.color_width, info.color_height);
  Out("kinects    %d\n", info.kinects);
  for (int k = 0; k < info.kinects; ++k) {
    const std::string name = "kinect" + std::to_string(k);
    const KinectCalibration c =
        ReadKinectCalibration(dir / "calibration" / (name + ".yml"), info);
    const RecordingSummary r = ScanRecording(dir, info, k, true, info.synthetic);
    Out("%s    serial %s; calibration RMS px: rgb %.3f, ir %.3f, rgb-ir %.3f, world "
        "%.3f\n",
        name.c_str(), c.serial.c_str(), c.rms_rgb_intrinsics, c.rms_ir_intrinsics,
        c.rms_rgb_ir_extrinsics, c.rms_world);
    PrintSpan("depth", r.depth);
    PrintSpan("colour", r.color);
    if (r.ignored_entries > 0)
      Out("  %lld INDEX entries of other kinds ignored\n",
          static_cast<long long>(r.ignored_entries));
    if (info.synthetic)
      Out("  %lld truth label images\n", static_cast<long long>(r.truth_labels));
    if (r.depth.frames == 0)
      throw InputError(dir / name / "INDEX.txt", "has no depth frames");
    // Not an error (FORMAT.md: kinds a reader does not use are ignored), but
    // the vote has no flow from this Kinect: say so, and what was there.
    if (r.color.frames == 0) {
      const bool bayer = info.color_encoding == ColorEncoding::kBayerGrbg;
      Out("  warning: no colour frame of color_encoding %s (%s); %lld entries of other "
          "kinds%s\n",
          ToString(info.color_encoding), bayer ? "b-*.pgm" : "r-*.ppm",
          static_cast<long long>(r.ignored_entries),
          r.ignored_entries > 0 ? ": is color_encoding right?" : "");
    }
  }
  // Frame sets as the pipeline will see them.
  FrameSetReaderOptions options;
  options.read_color = false;  // colour images were read above
  FrameSetReader reader(dir, info, options);
  FrameSet set;
  StreamingStats spread(1.0, 1e-5);
  std::vector<double> times;
  int64_t complete = 0;
  while (reader.Next(&set)) {
    times.push_back(set.host_time);
    spread.Add(set.time_spread_s);
    complete += std::all_of(set.views.begin(), set.views.end(),
                            [](const KinectFrame& v) { return v.has_depth; });
  }
  Out("frame sets %zu (%lld with all %d Kinects)\n", times.size(),
      static_cast<long long>(complete), info.kinects);
  PrintSpread(spread);
  const ViconCalibration vicon = ReadViconCalibration(dir / "calibration" / "vicon.yml");
  PrintSkeleton("vicon     ", dir / "vicon" / "skeleton.csv", info, vicon, times);
  if (info.synthetic)
    PrintSkeleton("truth     ", dir / "truth" / "joints.csv", info, vicon, times);
  return 0;
}

int InfoForeground(const fs::path& dir, const SequenceInfo& info) {
  const std::vector<ForegroundFile> files = ListForegroundClouds(dir / "foreground");
  if (files.empty())
    throw InputError(dir / "foreground", "has no f-<host_time>.pcd files");
  StreamingStats points(1e7, 1);
  int64_t dropped = 0;
  std::vector<int64_t> per_view;
  std::vector<double> times;
  for (const ForegroundFile& f : files) {
    const ForegroundCloud c = ReadForegroundPcd(f.file, info.kinects);
    points.Add(static_cast<double>(c.xyz.size()));
    dropped += c.dropped_points;
    times.push_back(f.host_time);
    for (uint8_t v : c.view) {
      if (v >= per_view.size()) per_view.resize(v + 1, 0);
      ++per_view[v];
    }
  }
  Out("kind       foreground clouds (no Kinect recordings)\n");
  Out("kinects    %d\n", info.kinects);
  Out("frame sets %zu clouds, %.6f .. %.6f (%.3f s)", files.size(), times.front(),
      times.back(), times.back() - times.front());
  if (files.size() > 1)
    Out(", %.3f Hz", (files.size() - 1) / (times.back() - times.front()));
  Out("\n  points per cloud median %.0f, min %.0f, max %.0f; %lld NaN points dropped\n",
      points.Quantile(0.5), points.min(), points.max(), static_cast<long long>(dropped));
  for (size_t v = 0; v < per_view.size(); ++v)
    Out("  view %zu: %lld points\n", v, static_cast<long long>(per_view[v]));
  const ViconCalibration vicon = ReadViconCalibration(dir / "calibration" / "vicon.yml");
  PrintSkeleton("vicon     ", dir / "vicon" / "skeleton.csv", info, vicon, times);
  if (info.synthetic)
    PrintSkeleton("truth     ", dir / "truth" / "joints.csv", info, vicon, times);
  return 0;
}

}  // namespace

int RunInfo(int argc, char** argv) {
  Args args(argc, argv, kUsage);
  if (args.HelpRequested()) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const std::vector<std::string> positional = args.Positional();
  if (positional.size() != 1) throw UsageError("expected one SEQUENCE folder");
  const fs::path dir = positional[0];
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir, fs::exists(dir, ec) ? "is not a folder (a sequence is a folder)"
                                              : "sequence folder not found");
  const SequenceInfo info = ReadSequenceInfo(dir / "sequence.yml");
  Out("sequence   %s (%s)\n", info.name.c_str(), dir.string().c_str());
  Out("subjects  ");
  for (const std::string& s : info.subjects) Out(" %s", s.c_str());
  Out("\nsynthetic  %s\n", info.synthetic ? "yes (truth/)" : "no");
  const int status =
      info.foreground_only ? InfoForeground(dir, info) : InfoRaw(dir, info);
  Out("valid\n");
  std::fputs(g_out.c_str(), stdout);
  return status;
}

}  // namespace mkpose
