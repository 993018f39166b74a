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

namespace {
// OpenCV's parser wants its own "%YAML:1.0" first line; a generic YAML writer
// puts "%YAML 1.2" or no directive at all. Same document either way.
std::string WithOpenCvDirective(std::string text) {
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 BOM
  if (text.compare(0, 6, "%YAML:") == 0) return text;
  if (text.compare(0, 6, "%YAML ") == 0) text.erase(0, text.find('\n'));
  if (text.compare(0, 1, "\n") == 0) text.erase(0, 1);
  return "%YAML:1.0\n" + (text.compare(0, 3, "---") == 0 ? text : "---\n" + text);
}
}  // namespace

YamlFile::YamlFile(const fs::path& file)
    : YamlFile(ReadFileBytes(file, size_t{64} << 20), file) {}

// Every FORMAT.md file is one document with a map at the top level. OpenCV
// 4.6 loops forever on some other shapes (found by fuzz_yaml: a top-level
// block list " - x\n- y\n- z\n", content after a "..." end marker, text
// after "---" on its line, a tagged top-level node "!Y - 3\n -\n#"; each also
// behind a byte order mark), so those are refused before OpenCV sees them.
void CheckOneTopLevelMap(const std::string& text, const fs::path& name) {
  // After a UTF-8 byte order mark, as WithOpenCvDirective() reads it.
  size_t pos = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int line = 0;
  bool content = false, ended = false;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line;
    const size_t first = text.find_first_not_of(" \t\r", pos);
    if (first < end && text[first] != '#') {
      // Markers count indented too: OpenCV reads " ...-" as one (and hangs).
      const bool start_marker = text.compare(first, 3, "---") == 0;
      const bool end_marker = text.compare(first, 3, "...") == 0;
      if ((start_marker || end_marker) && text.find_first_not_of(" \t\r", first + 3) < end)
        throw InputError(name, "line " + std::to_string(line) + ": text after '" +
                                   text.substr(first, 3) + "'");
      if (ended)
        throw InputError(name, "line " + std::to_string(line) +
                                   ": content after the document end marker '...'");
      if (end_marker) {
        ended = true;
      } else if (start_marker && content) {
        throw InputError(name, "line " + std::to_string(line) +
                                   ": a second YAML document ('---'); expected one");
      } else if (!start_marker && text[first] != '%' && !content) {
        if (text[first] == '-' || text[first] == '[')
          throw InputError(name, "top level is a list, not a map of keys");
        if (text[first] == '!')
          throw InputError(name, "line " + std::to_string(line) +
                                     ": top level is a tagged node, not a map of keys");
        content = true;
      }
    }
    pos = end + 1;
  }
}

YamlFile::YamlFile(const std::string& text, const fs::path& name) : name_(name) {
  CheckOneTopLevelMap(text, name);
  try {
    if (text.empty() || !fs_.open(WithOpenCvDirective(text),
                                  cv::FileStorage::READ | cv::FileStorage::MEMORY |
                                      cv::FileStorage::FORMAT_YAML))
      throw InputError(name, "empty or not OpenCV FileStorage YAML");
  } catch (const cv::Exception& e) {
    throw InputError(name, std::string("not valid OpenCV FileStorage YAML: ") + e.err);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // OpenCV's parser lets std::length_error out on some malformed input
    // (found by fuzz_yaml).
    throw InputError(name, std::string("not valid OpenCV FileStorage YAML: ") + e.what());
  }
}

cv::FileNode YamlFile::Node(const std::string& key) const {
  cv::FileNode root = fs_.root();
  if (!root.isMap()) throw InputError(name_, "top level is not a map of keys");
  cv::FileNode n = root[key];
  if (n.empty() || n.isNone()) throw InputError(name_, "missing key '" + key + "'");
  return n;
}

bool YamlFile::Has(const std::string& key) const {
  cv::FileNode root = fs_.root();
  if (!root.isMap()) return false;
  cv::FileNode n = root[key];
  return !(n.empty() || n.isNone());
}

double YamlFile::Real(const std::string& key) const {
  cv::FileNode n = Node(key);
  if (!n.isReal() && !n.isInt())
    throw InputError(name_, "key '" + key + "' is not a number");
  const double v = n.real();
  if (!std::isfinite(v)) throw InputError(name_, "key '" + key + "' is not finite");
  return v;
}

int YamlFile::Int(const std::string& key) const {
  cv::FileNode n = Node(key);
  if (n.isInt()) return static_cast<int>(n);
  // 4.0 is an integer written by a generic YAML writer; 4.5 is not.
  if (n.isReal() && std::floor(n.real()) == n.real() && std::abs(n.real()) < 1e9)
    return static_cast<int>(n.real());
  throw InputError(name_, "key '" + key + "' is not an integer");
}

std::string YamlFile::String(const std::string& key) const {
  cv::FileNode n = Node(key);
  if (n.isString()) return n.string();
  // An unquoted serial like 12345 reads as a number; keep its text.
  if (n.isInt()) return std::to_string(static_cast<int>(n));
  throw InputError(name_, "key '" + key + "' is not a string");
}

std::vector<std::string> YamlFile::Strings(const std::string& key) const {
  cv::FileNode n = Node(key);
  std::vector<std::string> out;
  if (n.isString()) return {n.string()};  // a one-element list written as a scalar
  if (!n.isSeq()) throw InputError(name_, "key '" + key + "' is not a list of strings");
  for (cv::FileNodeIterator it = n.begin(); it != n.end(); ++it) {
    cv::FileNode e = *it;
    if (e.isString())
      out.push_back(e.string());
    else if (e.isInt())
      out.push_back(std::to_string(static_cast<int>(e)));
    else
      throw InputError(name_, "key '" + key + "' has an element that is not a string");
  }
  return out;
}

std::vector<int> YamlFile::Ints(const std::string& key, size_t count) const {
  cv::FileNode n = Node(key);
  if (!n.isSeq() || n.size() != count)
    throw InputError(name_, "key '" + key + "' must be a list of " +
                                std::to_string(count) + " integers");
  std::vector<int> out;
  for (cv::FileNodeIterator it = n.begin(); it != n.end(); ++it) {
    cv::FileNode e = *it;
    if (!e.isInt())
      throw InputError(name_, "key '" + key + "' has a non-integer element");
    out.push_back(static_cast<int>(e));
  }
  return out;
}

Eigen::MatrixXd YamlFile::Matrix(const std::string& key, int rows, int cols) const {
  cv::FileNode n = Node(key);
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  cv::Mat m;
  if (n.isMap()) {
    // The shape first: OpenCV would allocate whatever rows x cols says
    // (found by fuzz_yaml: "rows: 100000000" asked for 48 GB).
    const cv::FileNode nr = n["rows"], nc = n["cols"], nd = n["data"];
    if (!nr.isInt() || !nc.isInt())
      throw InputError(name_, "key '" + key + "' is not an !!opencv-matrix (rows, cols)");
    const int r = static_cast<int>(nr), c = static_cast<int>(nc);
    const bool vector_transposed = r == cols && c == rows && (rows == 1 || cols == 1);
    if (!((r == rows && c == cols) || vector_transposed))
      throw InputError(name_, "key '" + key + "' is " + std::to_string(r) + "x" +
                                  std::to_string(c) + ", expected " + shape);
    if (!nd.isSeq() || static_cast<int>(nd.size()) != rows * cols)
      throw InputError(name_, "key '" + key + "' data does not have " +
                                  std::to_string(rows * cols) + " elements");
    try {
      n >> m;
    } catch (const cv::Exception& e) {
      throw InputError(name_,
                       "key '" + key + "' is not a valid !!opencv-matrix: " + e.err);
    } catch (const std::exception& e) {
      throw InputError(name_,
                       "key '" + key + "' is not a valid !!opencv-matrix: " + e.what());
    }
    if (m.empty()) throw InputError(name_, "key '" + key + "' is not an !!opencv-matrix");
  } else if (n.isSeq()) {
    // A plain list of rows*cols numbers, as a generic YAML writer would put it.
    std::vector<double> v;
    for (cv::FileNodeIterator it = n.begin(); it != n.end(); ++it) {
      cv::FileNode e = *it;
      if (!e.isReal() && !e.isInt())
        throw InputError(name_, "key '" + key + "' has a non-numeric element");
      v.push_back(e.real());
    }
    if (static_cast<int>(v.size()) != rows * cols)
      throw InputError(name_, "key '" + key + "' has " + std::to_string(v.size()) +
                                  " elements, expected " + shape);
    m = cv::Mat(v, true).reshape(1, rows);
  } else {
    throw InputError(name_, "key '" + key + "' is not a matrix");
  }
  if (m.channels() != 1)
    throw InputError(name_, "key '" + key + "' has " + std::to_string(m.channels()) +
                                " channels, expected 1");
  // A 1x5 distortion vector may be written 5x1 (cv::calibrateCamera's own output).
  if (m.rows == cols && m.cols == rows && (rows == 1 || cols == 1))
    m = m.reshape(1, rows);
  if (m.rows != rows || m.cols != cols)
    throw InputError(name_, "key '" + key + "' is " + std::to_string(m.rows) + "x" +
                                std::to_string(m.cols) + ", expected " + shape);
  cv::Mat d;
  m.convertTo(d, CV_64F);
  Eigen::MatrixXd out(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      out(r, c) = d.at<double>(r, c);
      if (!std::isfinite(out(r, c)))
        throw InputError(name_, "key '" + key + "' has a non-finite element");
    }
  return out;
}

Eigen::Isometry3d YamlFile::Rigid(const std::string& prefix) const {
  const Eigen::Matrix3d R = Matrix(prefix + "_R", 3, 3);
  const Eigen::Vector3d t = Matrix(prefix + "_t", 3, 1);
  // Calibration files print ~6-17 digits; anything looser is not a rotation.
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
      R.determinant() < 0)
    throw InputError(name_, "key '" + prefix + "_R' is not a rotation matrix");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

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
    info.synthetic = y.Int("synthetic") != 0;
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
  return ParseSequenceInfo(YamlFile(sequence_yml), sequence_yml.parent_path());
}

SequenceInfo ParseSequenceInfoText(const std::string& yaml, const std::string& name) {
  return ParseSequenceInfo(YamlFile(yaml, name), fs::path());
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
  return ParseKinectCalibration(YamlFile(kinect_yml), info);
}

KinectCalibration ParseKinectCalibrationText(const std::string& yaml,
                                             const std::string& name,
                                             const SequenceInfo& info) {
  return ParseKinectCalibration(YamlFile(yaml, name), info);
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
  return ParseViconCalibration(YamlFile(vicon_yml));
}

ViconCalibration ParseViconCalibrationText(const std::string& yaml,
                                           const std::string& name) {
  return ParseViconCalibration(YamlFile(yaml, name));
}

void WriteViconCalibration(const fs::path& vicon_yml, const ViconCalibration& c) {
  cv::FileStorage fs = internal::OpenForWrite(vicon_yml);
  internal::WriteRigid(fs, "world_from_vicon", c.world_from_vicon);
  fs << "rate_hz" << c.rate_hz;
  fs << "first_frame_host_time" << c.first_frame_host_time;
  fs.release();
}

}  // namespace mkpose
