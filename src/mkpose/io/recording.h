// fakenect-style recordings (kinect<k>/INDEX.txt and its files) and the
// streaming frame-set reader that assembles frame sets across the Kinects.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mkpose/io/sequence.h"
#include "mkpose/util/image.h"
#include "mkpose/util/options.h"

namespace mkpose {

// One INDEX.txt entry: <kind>-<host_time>-<dev_ts>.<ext>.
struct FrameFileName {
  char kind = 0;         // 'd' depth, 'b' Bayer, 'r' RGB24, others ignored
  double host_time = 0;  // seconds since the epoch, instant of exposure
  uint32_t dev_ts = 0;   // 60 MHz device clock, wraps after ~71.6 s
  std::string file_name;
};
// Parses a file name; false (no throw) when it is not of that form.
bool ParseFrameFileName(const std::string& name, FrameFileName* out);
// "d-1400000000.123456-123456789.pgm"
std::string FormatFrameFileName(char kind, double host_time, uint32_t dev_ts,
                                const char* ext);

// The truth label image of a depth frame: "d-<host>-<dev>.<ext>" -> "l-<host>-<dev>.pgm".
std::string LabelFileName(const std::string& depth_file_name);

constexpr double kDeviceClockHz = 60e6;
// Unwraps a 60 MHz uint32 device clock into seconds since its first sample.
// Feed one Kinect's readings in INDEX order (depth and colour share the clock):
// the signed step between readings survives the wrap (every ~71.6 s) and the
// small backward steps between interleaved depth and colour frames.
class DeviceClock {
 public:
  double Seconds(uint32_t dev_ts);

 private:
  bool started_ = false;
  uint32_t last_ = 0;
  int64_t ticks_ = 0;
};

// One Kinect's frames of a frame set: raw, undecoded (decoding is a stage).
struct KinectFrame {
  int kinect = 0;
  bool has_depth = false;
  double depth_host_time = 0;
  double depth_device_s = 0;  // unwrapped device clock, seconds since the stream start
  ImageU16 raw_depth;         // 11-bit values
  std::filesystem::path depth_file;
  bool has_color = false;  // a colour frame was matched (image empty unless read_color)
  double color_host_time = 0;
  ImageU8 color;  // GRBG mosaic (1 channel) or RGB (3 channels), as stored
  ColorEncoding color_encoding = ColorEncoding::kBayerGrbg;
  std::filesystem::path color_file;
  ImageU8 truth_labels;  // truth/kinect<k>/l-*.pgm when present and asked for
};

struct FrameSet {
  int index = 0;
  double host_time = 0;            // see FrameSetReader; never decreases
  double time_spread_s = 0;        // max - min host time of the set's depth frames
  std::vector<KinectFrame> views;  // one per Kinect, in Kinect order
};

struct FrameSetReaderOptions {
  // A Kinect's depth frame joins a set only within this distance (s) of the
  // set's time; otherwise that Kinect has no depth in the set.
  double max_offset_s = 0.025;
  // The colour frame nearest to a depth frame is used when within this time
  // (s): one and a half 30 Hz periods, so one dropped colour frame is bridged.
  double max_color_offset_s = 0.05;
  // Read the colour images (false: only their names and times are checked).
  bool read_color = true;
  // Read truth/kinect<k>/l-*.pgm for each depth frame (synthetic sequences).
  bool read_truth_labels = false;
  bool Check(std::string* why) const;
  void Register(OptionRegistry* r, const std::string& prefix);
};

// Streams frame sets in time order, holding a bounded look-ahead per Kinect
// (INDEX.txt is read line by line). The rule is documented in datasets/FORMAT.md.
class FrameSetReader {
 public:
  FrameSetReader(const std::filesystem::path& sequence_dir, const SequenceInfo& info,
                 const FrameSetReaderOptions& options);
  ~FrameSetReader();
  // False at the end of the sequence; throws InputError on a bad file.
  bool Next(FrameSet* set);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One Kinect's recording read once and checked (mkpose info): INDEX.txt as the
// reader checks it and, with read_images, every depth and colour image (and
// truth label image when read_truth_labels) decoded at the sequence's sizes.
struct StreamSummary {
  int64_t frames = 0;
  double first_host_time = 0, last_host_time = 0;
  // Mean rate over the span, (frames - 1) / span; 0 with fewer than 2 frames.
  double rate_hz() const {
    return frames > 1 && last_host_time > first_host_time
               ? (frames - 1) / (last_host_time - first_host_time)
               : 0;
  }
};
struct RecordingSummary {
  StreamSummary depth, color;
  int64_t ignored_entries = 0;  // INDEX entries of other kinds (a-*.dump, ...)
  int64_t truth_labels = 0;     // label images read
};
RecordingSummary ScanRecording(const std::filesystem::path& sequence_dir,
                               const SequenceInfo& info, int kinect, bool read_images,
                               bool read_truth_labels);

}  // namespace mkpose
