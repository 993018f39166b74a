// sequence.yml, calibration/kinect<k>.yml and calibration/vicon.yml
// (FORMAT.md), read with yaml-cpp and written with OpenCV FileStorage.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "mkpose/geometry/camera.h"

namespace mkpose {

enum class DepthEncoding { kRaw11Pgm, kRaw11Packed };
enum class ColorEncoding { kBayerGrbg, kRgb24 };
const char* ToString(DepthEncoding e);  // "raw11_pgm", "raw11_packed"
const char* ToString(ColorEncoding e);  // "bayer_grbg", "rgb24"

struct SequenceInfo {
  std::string name;
  int kinects = 4;
  std::vector<std::string> subjects;  // Vicon subject names, subject-index order
  DepthEncoding depth_encoding = DepthEncoding::kRaw11Pgm;
  ColorEncoding color_encoding = ColorEncoding::kBayerGrbg;
  int depth_width = 640, depth_height = 480;
  int color_width = 640, color_height = 480;
  bool synthetic = false;        // truth/ present
  bool foreground_only = false;  // foreground/ clouds instead of kinect<k>/ recordings
};

// libfreenect's zero-plane model constants (FORMAT.md "Depth decoding").
struct DepthModel {
  int const_shift = 200;
  double ref_pix_size_mm = 0.1042;
  double ref_dist_cm = 120;
  double dcmos_emitter_cm = 7.5;
};

struct KinectCalibration {
  std::string serial;
  CameraModel rgb;  // rgb_K, rgb_dist, color_size
  CameraModel ir;   // ir_K, ir_dist, depth_size (the depth image is the IR image)
  Eigen::Isometry3d rgb_from_ir = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d rgb_from_world = Eigen::Isometry3d::Identity();
  DepthModel depth;
  double rms_rgb_intrinsics = 0, rms_ir_intrinsics = 0, rms_rgb_ir_extrinsics = 0,
         rms_world = 0;

  Eigen::Isometry3d world_from_rgb() const { return rgb_from_world.inverse(); }
  Eigen::Isometry3d world_from_ir() const {
    return rgb_from_world.inverse() * rgb_from_ir;
  }
};

struct ViconCalibration {
  Eigen::Isometry3d world_from_vicon = Eigen::Isometry3d::Identity();
  double rate_hz = 100;
  double first_frame_host_time = 0;
};

// Each reader throws InputError naming the file and what is wrong (missing file
// or key, matrix of the wrong shape, bad value).
SequenceInfo ReadSequenceInfo(const std::filesystem::path& sequence_yml);
void WriteSequenceInfo(const std::filesystem::path& sequence_yml,
                       const SequenceInfo& info);
// width/height of the cameras come from the caller (sequence.yml's sizes).
KinectCalibration ReadKinectCalibration(const std::filesystem::path& kinect_yml,
                                        const SequenceInfo& info);
void WriteKinectCalibration(const std::filesystem::path& kinect_yml,
                            const KinectCalibration& calibration);
ViconCalibration ReadViconCalibration(const std::filesystem::path& vicon_yml);
void WriteViconCalibration(const std::filesystem::path& vicon_yml,
                           const ViconCalibration& c);

// The same parsers on text already in memory (fuzz targets); `name` is used in
// error messages. Sequence text has no folder, so nothing is inferred from one.
SequenceInfo ParseSequenceInfoText(const std::string& yaml, const std::string& name);
KinectCalibration ParseKinectCalibrationText(const std::string& yaml,
                                             const std::string& name,
                                             const SequenceInfo& info);
ViconCalibration ParseViconCalibrationText(const std::string& yaml,
                                           const std::string& name);

}  // namespace mkpose
