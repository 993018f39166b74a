#include "mkpose/io/sequence.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <system_error>

#include "mkpose/io/file_internal.h"
#include "mkpose/io/yaml_internal.h"
#include "mkpose/util/error.h"

namespace mkpose {

namespace fs = std::filesystem;

const char* ToString(DepthEncoding e) {
  return e == DepthEncoding::kRaw11Packed ? "raw11_packed" : "raw11_pgm";
}
const char* ToString(ColorEncoding e) {
  return e == ColorEncoding::kRgb24 ? "rgb24" : "bayer_grbg";
}

namespace internal {

void WriteMatrix(cv::FileStorage& fs, const std::string& key, const Eigen::MatrixXd& m) {
  cv::Mat c(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < m.rows(); ++r)
    for (int k = 0; k < m.cols(); ++k) c.at<double>(r, k) = m(r, k);
  fs << key << c;
}

void WriteRigid(cv::FileStorage& fs, const std::string& prefix,
                const Eigen::Isometry3d& T) {
  WriteMatrix(fs, prefix + "_R", T.linear());
  WriteMatrix(fs, prefix + "_t", T.translation());
}

cv::FileStorage OpenForWrite(const fs::path& file) {
  cv::FileStorage fs;
  bool ok = false;
  try {
    ok = fs.open(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception&) {
  }
  if (!ok) throw InputError(file, "cannot be written");
  return fs;
}

}  // namespace internal

using internal::YamlFile;

namespace {

// YamlFile's accessors check every node before use; this turns any yaml-cpp
// exception they missed into the file's InputError rather than a crash.
template <typename F>
auto Guarded(const YamlFile& y, F parse) {
  try {
    return parse();
  } catch (const YAML::Exception& e) {
    throw InputError(y.name(), std::string("unexpected YAML structure: ") + e.what());
  }
}

SequenceInfo ParseSequenceInfo(const YamlFile& y, const fs::path& dir) {
  SequenceInfo info;
  info.name = y.Has("name") ? y.String("name") : dir.filename().string();
  if (y.Has("kind")) {
    const std::string kind = y.String("kind");
    if (kind == "foreground")
      info.foreground_only = true;
    else if (kind != "raw")
      throw InputError(y.name(),
                       "key 'kind' is '" + kind + "', expected raw or foreground");
  } else if (!dir.empty()) {
    // FORMAT.md has no marker: a foreground/ folder without kinect0/ is one.
    std::error_code ec;
    info.foreground_only = fs::is_directory(dir / "foreground", ec) &&
                           !fs::is_directory(dir / "kinect0", ec);
  }
  info.kinects = y.Int("kinects");
  if (info.kinects < (info.foreground_only ? 0 : 1) || info.kinects > 16)
    throw InputError(y.name(), "key 'kinects' = " + std::to_string(info.kinects) +
                                   " is out of range 1..16");
  info.subjects = y.Strings("subjects");
  for (const std::string& s : info.subjects)
    if (s.empty() || s.find(':') != std::string::npos || s.find(',') != std::string::npos)
      throw InputError(y.name(), "subject name '" + s + "' is empty or has ':' or ','");
  if (info.subjects.size() > 15)  // labels are 16 * subject + segment in 8 bits
    throw InputError(y.name(), "more than 15 subjects");
  for (size_t i = 0; i < info.subjects.size(); ++i)
    for (size_t k = 0; k < i; ++k)
      if (info.subjects[i] ==
          info.subjects[k])  // the CSV's columns and labels would be ambiguous
        throw InputError(y.name(), "subject '" + info.subjects[i] + "' is listed twice");
  if (!info.foreground_only || y.Has("depth_encoding")) {
    const std::string d = y.String("depth_encoding");
    if (d == "raw11_pgm")
      info.depth_encoding = DepthEncoding::kRaw11Pgm;
    else if (d == "raw11_packed")
      info.depth_encoding = DepthEncoding::kRaw11Packed;
    else
      throw InputError(y.name(), "key 'depth_encoding' is '" + d +
                                     "', expected raw11_pgm or raw11_packed");
  }
  if (!info.foreground_only || y.Has("color_encoding")) {
    const std::string c = y.String("color_encoding");
    if (c == "bayer_grbg")
      info.color_encoding = ColorEncoding::kBayerGrbg;
    else if (c == "rgb24")
      info.color_encoding = ColorEncoding::kRgb24;
    else
      throw InputError(
          y.name(), "key 'color_encoding' is '" + c + "', expected bayer_grbg or rgb24");
  }
  auto size = [&](const char* key, int* w, int* h) {
    if (info.foreground_only && !y.Has(key)) return;
    const std::vector<int> s = y.Ints(key, 2);
    if (s[0] < 8 || s[1] < 2 || s[0] > 8192 || s[1] > 8192)
      throw InputError(y.name(), std::string("key '") + key + "' is out of range");
    *w = s[0];
    *h = s[1];
  };
  size("depth_size", &info.depth_width, &info.depth_height);
  size("color_size", &info.color_width, &info.color_height);
  if (!info.foreground_only && info.depth_encoding == DepthEncoding::kRaw11Packed &&
      (info.depth_width * info.depth_height) % 8 != 0)
    throw InputError(y.name(),
                     "raw11_packed needs depth_size width*height divisible by 8");
  if (!info.foreground_only && info.color_encoding == ColorEncoding::kBayerGrbg &&
      (info.color_width % 2 != 0 || info.color_height % 2 != 0))
    throw InputError(y.name(), "bayer_grbg needs an even color_size");
  if (y.Has("synthetic")) {
    const int synthetic = y.Int("synthetic");
    if (synthetic != 0 && synthetic != 1)
      throw InputError(y.name(), "key 'synthetic' = " + std::to_string(synthetic) +
                                     ", expected 0 or 1");
    info.synthetic = synthetic == 1;
  } else if (!dir.empty()) {
    std::error_code ec;
    info.synthetic = fs::is_directory(dir / "truth", ec);
  }
  return info;
}

KinectCalibration ParseKinectCalibration(const YamlFile& y, const SequenceInfo& info) {
  KinectCalibration c;
  c.serial = y.String("serial");
  auto camera = [&](const std::string& prefix, int w, int h, CameraModel* cam) {
    cam->width = w;
    cam->height = h;
    cam->K = y.Matrix(prefix + "_K", 3, 3);
    cam->dist = y.Matrix(prefix + "_dist", 1, 5).transpose();
    const Eigen::Matrix3d& K = cam->K;
    if (!(K(0, 0) > 0 && K(1, 1) > 0) || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 ||
        K(2, 2) != 1)
      throw InputError(
          y.name(),
          "key '" + prefix + "_K' is not an intrinsic matrix [fx s cx; 0 fy cy; 0 0 1]");
  };
  camera("rgb", info.color_width, info.color_height, &c.rgb);
  camera("ir", info.depth_width, info.depth_height, &c.ir);
  c.rgb_from_ir = y.Rigid("rgb_from_ir");
  c.rgb_from_world = y.Rigid("rgb_from_world");
  c.depth.const_shift = y.Int("depth_const_shift");
  c.depth.ref_pix_size_mm = y.Real("depth_ref_pix_size");
  c.depth.ref_dist_cm = y.Real("depth_ref_dist");
  c.depth.dcmos_emitter_cm = y.Real("depth_dcmos_emitter");
  if (!(c.depth.ref_pix_size_mm > 0 && c.depth.ref_dist_cm > 0 &&
        c.depth.dcmos_emitter_cm > 0))
    throw InputError(y.name(), "depth model constants must be positive");
  c.rms_rgb_intrinsics = y.Real("rms_rgb_intrinsics");
  c.rms_ir_intrinsics = y.Real("rms_ir_intrinsics");
  c.rms_rgb_ir_extrinsics = y.Real("rms_rgb_ir_extrinsics");
  c.rms_world = y.Real("rms_world");
  return c;
}

ViconCalibration ParseViconCalibration(const YamlFile& y) {
  ViconCalibration c;
  c.world_from_vicon = y.Rigid("world_from_vicon");
  c.rate_hz = y.Real("rate_hz");
  if (!(c.rate_hz > 0 && c.rate_hz <= 100000))
    throw InputError(y.name(), "key 'rate_hz' must be in (0, 100000]");
  c.first_frame_host_time = y.Real("first_frame_host_time");
  return c;
}

}  // namespace

SequenceInfo ReadSequenceInfo(const fs::path& sequence_yml) {
  const YamlFile y(sequence_yml);
  return Guarded(y, [&] { return ParseSequenceInfo(y, sequence_yml.parent_path()); });
}

SequenceInfo ParseSequenceInfoText(const std::string& yaml, const std::string& name) {
  const YamlFile y(yaml, name);
  return Guarded(y, [&] { return ParseSequenceInfo(y, fs::path()); });
}

void WriteSequenceInfo(const fs::path& sequence_yml, const SequenceInfo& info) {
  cv::FileStorage fs = internal::OpenForWrite(sequence_yml);
  fs << "name" << info.name;
  if (info.foreground_only)
    fs << "kind"
       << "foreground";
  fs << "kinects" << info.kinects;
  fs << "subjects"
     << "[";
  for (const std::string& s : info.subjects) fs << s;
  fs << "]";
  fs << "depth_encoding" << ToString(info.depth_encoding);
  fs << "color_encoding" << ToString(info.color_encoding);
  fs << "depth_size"
     << "[" << info.depth_width << info.depth_height << "]";
  fs << "color_size"
     << "[" << info.color_width << info.color_height << "]";
  fs << "synthetic" << (info.synthetic ? 1 : 0);
  fs.release();
}

KinectCalibration ReadKinectCalibration(const fs::path& kinect_yml,
                                        const SequenceInfo& info) {
  const YamlFile y(kinect_yml);
  return Guarded(y, [&] { return ParseKinectCalibration(y, info); });
}

KinectCalibration ParseKinectCalibrationText(const std::string& yaml,
                                             const std::string& name,
                                             const SequenceInfo& info) {
  const YamlFile y(yaml, name);
  return Guarded(y, [&] { return ParseKinectCalibration(y, info); });
}

void WriteKinectCalibration(const fs::path& kinect_yml, const KinectCalibration& c) {
  cv::FileStorage fs = internal::OpenForWrite(kinect_yml);
  fs << "serial" << c.serial;
  internal::WriteMatrix(fs, "rgb_K", c.rgb.K);
  internal::WriteMatrix(fs, "rgb_dist", c.rgb.dist.transpose());
  internal::WriteMatrix(fs, "ir_K", c.ir.K);
  internal::WriteMatrix(fs, "ir_dist", c.ir.dist.transpose());
  internal::WriteRigid(fs, "rgb_from_ir", c.rgb_from_ir);
  internal::WriteRigid(fs, "rgb_from_world", c.rgb_from_world);
  fs << "depth_const_shift" << c.depth.const_shift;
  fs << "depth_ref_pix_size" << c.depth.ref_pix_size_mm;
  fs << "depth_ref_dist" << c.depth.ref_dist_cm;
  fs << "depth_dcmos_emitter" << c.depth.dcmos_emitter_cm;
  fs << "rms_rgb_intrinsics" << c.rms_rgb_intrinsics;
  fs << "rms_ir_intrinsics" << c.rms_ir_intrinsics;
  fs << "rms_rgb_ir_extrinsics" << c.rms_rgb_ir_extrinsics;
  fs << "rms_world" << c.rms_world;
  fs.release();
}

ViconCalibration ReadViconCalibration(const fs::path& vicon_yml) {
  const YamlFile y(vicon_yml);
  return Guarded(y, [&] { return ParseViconCalibration(y); });
}

ViconCalibration ParseViconCalibrationText(const std::string& yaml,
                                           const std::string& name) {
  const YamlFile y(yaml, name);
  return Guarded(y, [&] { return ParseViconCalibration(y); });
}

void WriteViconCalibration(const fs::path& vicon_yml, const ViconCalibration& c) {
  cv::FileStorage fs = internal::OpenForWrite(vicon_yml);
  internal::WriteRigid(fs, "world_from_vicon", c.world_from_vicon);
  fs << "rate_hz" << c.rate_hz;
  fs << "first_frame_host_time" << c.first_frame_host_time;
  fs.release();
}

}  // namespace mkpose
