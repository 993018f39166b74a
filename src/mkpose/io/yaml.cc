// The YAML reader of io/yaml_internal.h, on yaml-cpp.
//
// It used to be OpenCV's FileStorage parser. OpenCV 4.6 never returns on
// several kinds of malformed text: a top-level block list, content after a
// "..." end marker, text after "---" on its line, a tagged top-level node,
// a top-level line starting with '.' (found by fuzz_yaml). Each was refused by
// a line check in front of OpenCV, and the fuzzer kept finding the next one,
// so the parser itself was replaced. yaml-cpp reads everything OpenCV writes
// once OpenCV's "%YAML:1.0" first line is made a comment, and also what
// generic YAML writers put (block lists at the key's own indentation, which
// OpenCV could not read).
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "mkpose/io/file_internal.h"
#include "mkpose/io/yaml_internal.h"
#include "mkpose/util/error.h"

namespace mkpose::internal {

namespace fs = std::filesystem;

namespace {

// A calibration file is a few KB; the bound keeps a malformed one from making
// yaml-cpp build millions of nodes.
constexpr size_t kMaxYamlBytes = size_t{1} << 20;

// OpenCV writes "%YAML:1.0", which is not a YAML directive ("%YAML 1.0" is).
// The line becomes a comment, so the line numbers in errors stay the file's.
std::string WithoutOpenCvDirective(std::string text) {
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 BOM
  if (text.compare(0, 6, "%YAML:") == 0) text[0] = '#';
  return text;
}

std::string Where(const YAML::Mark& mark) {
  if (mark.is_null()) return "";
  return "line " + std::to_string(mark.line + 1) + ", column " +
         std::to_string(mark.column + 1) + ": ";
}

// A number as YAML's core schema writes it, and as OpenCV and generic writers
// print it: 42, -7, +3, 0., 1.5e+02, .5, .inf, -.Inf, .nan. `integer` is set
// for the [-+]?[0-9]+ form (whose value must then fit in a long long).
struct ScalarNumber {
  double value = 0;
  std::optional<long long> integer;
};

std::optional<ScalarNumber> ParseNumber(const std::string& text) {
  const char* b = text.data();
  const char* e = b + text.size();
  bool negative = false;
  if (b < e && (*b == '+' || *b == '-')) {
    negative = *b == '-';
    ++b;
  }
  if (b == e) return std::nullopt;
  std::string lower(b, e);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (lower == ".inf") return ScalarNumber{negative ? -kInf : kInf, std::nullopt};
  if (lower == ".nan")
    return ScalarNumber{std::numeric_limits<double>::quiet_NaN(), std::nullopt};
  if (std::all_of(b, e, [](char c) { return c >= '0' && c <= '9'; })) {
    unsigned long long u = 0;
    const auto r = std::from_chars(b, e, u);
    if (r.ec != std::errc() || r.ptr != e ||
        u > static_cast<unsigned long long>(std::numeric_limits<long long>::max()))
      return std::nullopt;
    const long long i = negative ? -static_cast<long long>(u) : static_cast<long long>(u);
    return ScalarNumber{static_cast<double>(i), i};
  }
  // Only digits, one '.', an exponent: from_chars alone would also take
  // "inf", "nan" and hexadecimal-looking text.
  if (!std::all_of(b, e, [](char c) {
        return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' ||
               c == '-';
      }))
    return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(b, e, v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return ScalarNumber{negative ? -v : v, std::nullopt};
}

// The number in a plain (unquoted) scalar; nullopt for a missing node, a
// quoted scalar (a string, as in any YAML reader) or text. yaml-cpp tags a
// quoted scalar "!" and a plain one "?" (or its explicit tag).
std::optional<ScalarNumber> NumberOf(const YAML::Node& n) {
  if (!n.IsDefined() || !n.IsScalar() || n.Tag() == "!") return std::nullopt;
  return ParseNumber(n.Scalar());
}

// The same written as an integer, in int's range.
std::optional<int> IntOf(const YAML::Node& n) {
  const std::optional<ScalarNumber> v = NumberOf(n);
  if (!v || !v->integer || *v->integer < std::numeric_limits<int>::min() ||
      *v->integer > std::numeric_limits<int>::max())
    return std::nullopt;
  return static_cast<int>(*v->integer);
}

// For counting documents.
struct IgnoreEvents : YAML::EventHandler {
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

YamlFile::YamlFile(const fs::path& file)
    : YamlFile(ReadFileBytes(file, kMaxYamlBytes), file) {}

YamlFile::YamlFile(const std::string& text, const fs::path& name) : name_(name) {
  if (text.size() > kMaxYamlBytes)
    throw InputError(name, "is larger than " + std::to_string(kMaxYamlBytes) +
                               " bytes; a FORMAT.md YAML file is a few KB");
  const std::string yaml = WithoutOpenCvDirective(text);
  bool second_document = false;
  try {
    root_ = YAML::Load(yaml);
    // A second document is refused, not ignored. (Not YAML::LoadAll: on a
    // stray ',' at the top level it makes empty documents forever.)
    std::istringstream in(yaml);
    YAML::Parser parser(in);
    IgnoreEvents ignore;
    second_document = parser.HandleNextDocument(ignore) && parser.HandleNextDocument(ignore);
  } catch (const YAML::Exception& e) {
    throw InputError(name, "not valid YAML: " + Where(e.mark) + e.msg);
  } catch (const std::exception& e) {
    throw InputError(name, std::string("not valid YAML: ") + e.what());
  }
  if (second_document) throw InputError(name, "does not hold exactly one YAML document");
  if (root_.IsNull()) throw InputError(name, "empty: no YAML map of keys");
  if (root_.IsSequence())
    throw InputError(name, "top level is a list, not a map of keys");
  if (!root_.IsMap()) throw InputError(name, "top level is not a map of keys");
  // A key written twice is an error in YAML, but yaml-cpp keeps both and a
  // lookup finds the first: refuse it in the top-level map and in the maps
  // one level down (the matrices), where mkpose's keys are.
  auto check_keys = [&](const YAML::Node& map, const std::string& where) {
    std::vector<std::string> keys;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) continue;
      const std::string& k = kv.first.Scalar();
      if (std::find(keys.begin(), keys.end(), k) != keys.end())
        throw InputError(name, "key '" + where + k + "' is written twice");
      keys.push_back(k);
    }
  };
  check_keys(root_, "");
  for (const auto& kv : root_)
    if (kv.second.IsMap() && kv.first.IsScalar())
      check_keys(kv.second, kv.first.Scalar() + ".");
}

YAML::Node YamlFile::Node(const std::string& key) const {
  const YAML::Node& root = root_;  // const: a lookup never inserts
  YAML::Node n = root[key];
  if (!n.IsDefined() || n.IsNull()) throw InputError(name_, "missing key '" + key + "'");
  return n;
}

bool YamlFile::Has(const std::string& key) const {
  const YAML::Node& root = root_;
  const YAML::Node n = root[key];
  return n.IsDefined() && !n.IsNull();
}

double YamlFile::Number(const YAML::Node& n, const std::string& key,
                        const char* what) const {
  const std::optional<ScalarNumber> v = NumberOf(n);
  if (!v) throw InputError(name_, "key '" + key + "' " + what);
  return v->value;
}

double YamlFile::Real(const std::string& key) const {
  const double v = Number(Node(key), key, "is not a number");
  if (!std::isfinite(v)) throw InputError(name_, "key '" + key + "' is not finite");
  return v;
}

int YamlFile::Int(const std::string& key) const {
  const YAML::Node n = Node(key);
  if (const std::optional<int> i = IntOf(n)) return *i;
  // 4.0 is an integer written by a generic YAML writer; 4.5 is not.
  const std::optional<ScalarNumber> v = NumberOf(n);
  if (v && !v->integer && std::floor(v->value) == v->value && std::abs(v->value) < 1e9)
    return static_cast<int>(v->value);
  if (v && std::floor(v->value) == v->value)
    throw InputError(name_, "key '" + key + "' = " + n.Scalar() +
                                " is an integer out of range (|value| < 1e9)");
  throw InputError(name_, "key '" + key + "' is not an integer");
}

std::string YamlFile::String(const std::string& key) const {
  const YAML::Node n = Node(key);
  // An unquoted serial like 012345 is a string here, digits kept.
  if (!n.IsScalar()) throw InputError(name_, "key '" + key + "' is not a string");
  return n.Scalar();
}

std::vector<std::string> YamlFile::Strings(const std::string& key) const {
  const YAML::Node n = Node(key);
  if (n.IsScalar()) return {n.Scalar()};  // a one-element list written as a scalar
  if (!n.IsSequence())
    throw InputError(name_, "key '" + key + "' is not a list of strings");
  std::vector<std::string> out;
  for (const YAML::Node& e : n) {
    if (!e.IsScalar())
      throw InputError(name_, "key '" + key + "' has an element that is not a string");
    out.push_back(e.Scalar());
  }
  return out;
}

std::vector<int> YamlFile::Ints(const std::string& key, size_t count) const {
  const YAML::Node n = Node(key);
  if (!n.IsSequence() || n.size() != count)
    throw InputError(name_, "key '" + key + "' must be a list of " +
                                std::to_string(count) + " integers");
  std::vector<int> out;
  for (const YAML::Node& e : n) {
    const std::optional<int> i = IntOf(e);
    if (!i) throw InputError(name_, "key '" + key + "' has a non-integer element");
    out.push_back(*i);
  }
  return out;
}

YAML::Node YamlFile::MatrixData(const YAML::Node& n, const std::string& key, int rows,
                                int cols) const {
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  const size_t count = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  if (n.IsSequence()) {
    // A plain list of rows*cols numbers, as a generic YAML writer would put it.
    if (n.size() != count)
      throw InputError(name_, "key '" + key + "' has " + std::to_string(n.size()) +
                                  " elements, expected " + shape);
    return n;
  }
  if (!n.IsMap()) throw InputError(name_, "key '" + key + "' is not a matrix");
  // An !!opencv-matrix: rows, cols, dt, data (row-major).
  const std::optional<int> r = IntOf(n["rows"]), c = IntOf(n["cols"]);
  if (!r || !c)
    throw InputError(name_, "key '" + key + "' is not an !!opencv-matrix (rows, cols)");
  // A 1x5 distortion vector may be written 5x1 (cv::calibrateCamera's own
  // output); a vector's data reads the same either way.
  const bool vector_transposed = *r == cols && *c == rows && (rows == 1 || cols == 1);
  if (!((*r == rows && *c == cols) || vector_transposed))
    throw InputError(name_, "key '" + key + "' is " + std::to_string(*r) + "x" +
                                std::to_string(*c) + ", expected " + shape);
  // dt: an optional channel count and OpenCV's depth letter (u c w s i f d h).
  const YAML::Node nd = n["dt"];
  if (!nd.IsDefined() || !nd.IsScalar())
    throw InputError(name_, "key '" + key + "' is not an !!opencv-matrix (dt)");
  const std::string dt = nd.Scalar();
  size_t digits = 0;
  while (digits < dt.size() && dt[digits] >= '0' && dt[digits] <= '9') ++digits;
  if (dt.size() != digits + 1 ||
      std::string("ucwsifdh").find(dt.back()) == std::string::npos)
    throw InputError(name_, "key '" + key + "' has dt '" + dt +
                                "', not an OpenCV element type such as d");
  const int channels =
      digits == 0 ? 1 : std::atoi(dt.substr(0, std::min<size_t>(digits, 4)).c_str());
  if (channels != 1)
    throw InputError(name_, "key '" + key + "' has " + std::to_string(channels) +
                                " channels, expected 1");
  const YAML::Node data = n["data"];
  if (!data.IsDefined() || !data.IsSequence() || data.size() != count)
    throw InputError(name_, "key '" + key + "' data does not have " +
                                std::to_string(count) + " elements");
  return data;
}

Eigen::MatrixXd YamlFile::Matrix(const std::string& key, int rows, int cols) const {
  const YAML::Node data = MatrixData(Node(key), key, rows, cols);
  Eigen::MatrixXd out(rows, cols);
  int k = 0;
  for (const YAML::Node& e : data) {
    const double v = Number(e, key, "has a non-numeric element");
    if (!std::isfinite(v))
      throw InputError(name_, "key '" + key + "' has a non-finite element");
    out(k / cols, k % cols) = v;
    ++k;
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

}  // namespace mkpose::internal
