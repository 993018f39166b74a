// foreground/f-<host_time>.pcd: PCL binary PCD, world frame, fields x y z rgb view.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mkpose {

struct ForegroundCloud {
  std::vector<Eigen::Vector3f> xyz;  // world frame, metres
  std::vector<uint32_t> rgb;         // packed 0x00RRGGBB
  std::vector<uint8_t> view;         // Kinect index
  int64_t dropped_points = 0;        // NaN/inf points skipped while reading
};

// Reads DATA binary (what pcl::io::savePCDFileBinary writes) and
// binary_compressed; fields found by name, other fields and padding skipped;
// x y z F4/F8, rgb any 4-byte type, view any integer or float type holding
// 0..255. Throws InputError on missing fields, a bad header, truncated or
// oversized data, and (kinects > 0) a view that is not one of the sequence's
// kinects Kinects.
ForegroundCloud ReadForegroundPcd(const std::filesystem::path& file, int kinects = 0);
ForegroundCloud ParseForegroundPcd(const std::string& bytes, const std::string& name);
// x y z rgb (F4, as PCL's PointXYZRGB) view (U1), DATA binary.
void WriteForegroundPcd(const std::filesystem::path& file, const ForegroundCloud& cloud);

// foreground/f-<host_time>.pcd, host_time printed with %f.
bool ParseForegroundFileName(const std::string& name, double* host_time);
std::string FormatForegroundFileName(double host_time);
struct ForegroundFile {
  double host_time = 0;
  std::filesystem::path file;
};
// The f-*.pcd files of a foreground/ folder in time order (other files ignored).
std::vector<ForegroundFile> ListForegroundClouds(
    const std::filesystem::path& foreground_dir);

}  // namespace mkpose
