// Private to io/*.cc: typed, checked access to the YAML files of FORMAT.md.
// Every failure is an InputError naming the file and the key. Read with
// yaml-cpp (OpenCV 4.6's FileStorage parser never returns on some malformed
// input, found by fuzz_yaml); written with OpenCV FileStorage, as FORMAT.md
// says the files are.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <opencv2/core/persistence.hpp>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace mkpose::internal {

class YamlFile {
 public:
  explicit YamlFile(const std::filesystem::path& file);
  // From text already in memory (fuzz targets); `name` is used in errors.
  YamlFile(const std::string& text, const std::filesystem::path& name);

  bool Has(const std::string& key) const;
  double Real(const std::string& key) const;
  int Int(const std::string& key) const;
  std::string String(const std::string& key) const;
  std::vector<std::string> Strings(const std::string& key) const;
  std::vector<int> Ints(const std::string& key, size_t count) const;
  // An !!opencv-matrix (or a plain list) of exactly rows x cols finite values.
  Eigen::MatrixXd Matrix(const std::string& key, int rows, int cols) const;
  // <prefix>_R (a rotation) and <prefix>_t.
  Eigen::Isometry3d Rigid(const std::string& prefix) const;
  const std::filesystem::path& name() const { return name_; }

 private:
  YAML::Node Node(const std::string& key) const;
  // The number in a plain scalar, or an InputError naming `key`.
  double Number(const YAML::Node& n, const std::string& key, const char* what) const;
  // The rows*cols numbers of matrix `n` (a plain list, or an
  // !!opencv-matrix's data once its shape and dt are checked).
  YAML::Node MatrixData(const YAML::Node& n, const std::string& key, int rows,
                        int cols) const;
  std::filesystem::path name_;
  YAML::Node root_;
};

cv::FileStorage OpenForWrite(const std::filesystem::path& file);
void WriteMatrix(cv::FileStorage& fs, const std::string& key, const Eigen::MatrixXd& m);
void WriteRigid(cv::FileStorage& fs, const std::string& prefix,
                const Eigen::Isometry3d& T);

}  // namespace mkpose::internal
