#include "mkpose/io/pcd.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <system_error>

#include "mkpose/io/file_internal.h"
#include "mkpose/util/error.h"

namespace mkpose {

namespace fs = std::filesystem;

namespace {

struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  size_t offset = 0;  // within a point (binary) or a field block (compressed)
};

std::vector<std::string> Words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> out;
  std::string w;
  while (s >> w) out.push_back(w);
  return out;
}

bool ParseCount(const std::string& w, int64_t* v) {
  const auto r = std::from_chars(w.data(), w.data() + w.size(), *v);
  return r.ec == std::errc() && r.ptr == w.data() + w.size() && *v >= 0;
}

// liblzf's decompressor (PCL's binary_compressed uses LZF); false on corrupt input.
bool LzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  size_t i = 0, o = 0;
  while (i < in_size) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const size_t len = ctrl + 1;
      if (i + len > in_size || o + len > out_size) return false;
      std::memcpy(out + o, in + i, len);
      i += len;
      o += len;
    } else {  // back reference
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (i >= in_size) return false;
        len += in[i++];
      }
      len += 2;
      if (i >= in_size) return false;
      const size_t back = ((ctrl & 0x1f) << 8) + in[i++] + 1;
      if (back > o || o + len > out_size) return false;
      for (size_t k = 0; k < len; ++k, ++o) out[o] = out[o - back];
    }
  }
  return o == out_size;
}

double ReadNumber(const uint8_t* p, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
    case 'U': {
      uint64_t v = 0;
      std::memcpy(&v, p, f.size);  // little-endian, as PCL writes on x86
      return static_cast<double>(v);
    }
    default: {
      int64_t v = 0;
      std::memcpy(&v, p, f.size);
      const int shift = 64 - 8 * f.size;
      return static_cast<double>((v << shift) >> shift);  // sign-extend
    }
  }
}

}  // namespace

ForegroundCloud ParseForegroundPcd(const std::string& bytes, const std::string& name) {
  std::vector<Field> fields;
  int64_t width = -1, height = -1, points = -1;
  std::string data;
  size_t pos = 0;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  while (data.empty()) {
    if (pos >= bytes.size()) throw InputError(name, "truncated header: no DATA line");
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string line = bytes.substr(pos, end - pos);
    pos = std::min(end + 1, bytes.size() + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> w = Words(line);
    if (w.empty()) continue;
    const std::string& key = w[0];
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      for (size_t i = 1; i < w.size(); ++i) fields.push_back({w[i]});
    } else if (key == "SIZE") {
      for (size_t i = 1; i < w.size(); ++i) {
        int64_t v;
        if (!ParseCount(w[i], &v) || (v != 1 && v != 2 && v != 4 && v != 8))
          throw InputError(name, "SIZE '" + w[i] + "' is not 1, 2, 4 or 8");
        sizes.push_back(static_cast<int>(v));
      }
    } else if (key == "TYPE") {
      for (size_t i = 1; i < w.size(); ++i) {
        if (w[i] != "F" && w[i] != "U" && w[i] != "I")
          throw InputError(name, "TYPE '" + w[i] + "' is not F, U or I");
        types.push_back(w[i][0]);
      }
    } else if (key == "COUNT") {
      for (size_t i = 1; i < w.size(); ++i) {
        int64_t v;
        if (!ParseCount(w[i], &v) || v < 1 || v > 1000000)
          throw InputError(name, "COUNT '" + w[i] + "' is not a positive count");
        counts.push_back(static_cast<int>(v));
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      int64_t v;
      if (w.size() != 2 || !ParseCount(w[1], &v) || v > (int64_t{1} << 32))
        throw InputError(name, key + " is not a count");
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = v;
    } else if (key == "DATA") {
      if (w.size() != 2) throw InputError(name, "malformed DATA line");
      data = w[1];
    } else {
      throw InputError(name, "unknown header line '" + line.substr(0, 40) + "'");
    }
  }
  if (fields.empty()) throw InputError(name, "no FIELDS line");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size())
    throw InputError(name, "FIELDS, SIZE, TYPE and COUNT have different lengths");
  if (width < 0 || height < 0) throw InputError(name, "no WIDTH or HEIGHT line");
  if (points < 0) points = width * height;
  if (points != width * height) throw InputError(name, "POINTS is not WIDTH * HEIGHT");
  size_t point_size = 0;
  for (size_t i = 0; i < fields.size(); ++i) {
    fields[i].size = sizes[i];
    fields[i].type = types[i];
    fields[i].count = counts[i];
    if (types[i] == 'F' && sizes[i] != 4 && sizes[i] != 8)
      throw InputError(
          name, "field " + fields[i].name + " is F of size " + std::to_string(sizes[i]));
    fields[i].offset = point_size;
    point_size += static_cast<size_t>(sizes[i]) * counts[i];
  }
  auto find = [&](const char* field) -> const Field& {
    for (const Field& f : fields)
      if (f.name == field) {
        if (f.count != 1)
          throw InputError(name, std::string("field ") + field + " has COUNT != 1");
        return f;
      }
    throw InputError(name, std::string("has no field '") + field +
                               "' (FORMAT.md: fields x y z rgb view)");
  };
  const Field &fx = find("x"), &fy = find("y"), &fz = find("z"), &frgb = find("rgb"),
              &fview = find("view");
  if (fx.type != 'F' || fy.type != 'F' || fz.type != 'F')
    throw InputError(name, "x, y, z are not floating point");
  if (frgb.size != 4) throw InputError(name, "field rgb is not 4 bytes");

  const size_t n = static_cast<size_t>(points);
  const uint8_t* body =
      reinterpret_cast<const uint8_t*>(bytes.data()) + std::min(pos, bytes.size());
  const size_t body_size = bytes.size() - std::min(pos, bytes.size());
  std::vector<uint8_t> unpacked;
  // Address of field f of point i: binary is point-major, compressed field-major.
  bool field_major = false;
  const uint8_t* base = body;
  if (data == "binary") {
    if (n != 0 && point_size > body_size / n + 1)
      throw InputError(name, "truncated: " + std::to_string(body_size) +
                                 " data bytes for " + std::to_string(n) + " points");
    if (body_size < n * point_size)
      throw InputError(name, "truncated: " + std::to_string(body_size) +
                                 " data bytes, expected " +
                                 std::to_string(n * point_size));
    if (body_size > n * point_size)
      throw InputError(name, "oversized: " + std::to_string(body_size - n * point_size) +
                                 " bytes after the points");
  } else if (data == "binary_compressed") {
    if (body_size < 8) throw InputError(name, "truncated: no compressed sizes");
    uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, body, 4);
    std::memcpy(&uncompressed, body + 4, 4);
    if (n != 0 && point_size > uncompressed / n + 1)
      throw InputError(name, "compressed data size does not match POINTS");
    if (uncompressed != n * point_size)
      throw InputError(name, "uncompressed size " + std::to_string(uncompressed) +
                                 " does not match POINTS * point size " +
                                 std::to_string(n * point_size));
    if (compressed > body_size - 8) throw InputError(name, "truncated compressed data");
    unpacked.resize(uncompressed);
    if (uncompressed > 0 &&
        !LzfDecompress(body + 8, compressed, unpacked.data(), uncompressed))
      throw InputError(name, "corrupt compressed data");
    base = unpacked.data();
    field_major = true;
  } else {
    throw InputError(name, "DATA " + data + " is not supported (FORMAT.md: binary PCD)");
  }
  auto at = [&](const Field& f, size_t i) {
    return field_major ? base + f.offset * n + i * f.size
                       : base + i * point_size + f.offset;
  };

  ForegroundCloud cloud;
  cloud.xyz.reserve(n);
  cloud.rgb.reserve(n);
  cloud.view.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p(static_cast<float>(ReadNumber(at(fx, i), fx)),
                            static_cast<float>(ReadNumber(at(fy, i), fy)),
                            static_cast<float>(ReadNumber(at(fz, i), fz)));
    if (!p.allFinite()) {
      ++cloud.dropped_points;
      continue;
    }
    const double view = ReadNumber(at(fview, i), fview);
    if (!(view >= 0 && view <= 255 && view == std::floor(view)))
      throw InputError(name, "point " + std::to_string(i) + " has view " +
                                 std::to_string(view) + ", not a Kinect index 0..255");
    uint32_t rgb;
    std::memcpy(&rgb, at(frgb, i), 4);
    cloud.xyz.push_back(p);
    cloud.rgb.push_back(rgb & 0x00ffffffu);
    cloud.view.push_back(static_cast<uint8_t>(view));
  }
  return cloud;
}

ForegroundCloud ReadForegroundPcd(const fs::path& file, int kinects) {
  ForegroundCloud cloud =
      ParseForegroundPcd(internal::ReadFileBytes(file, size_t{1} << 31), file.string());
  if (kinects > 0)
    for (uint8_t v : cloud.view)
      if (v >= kinects)
        throw InputError(file, "has view " + std::to_string(v) +
                                   " but the sequence has " + std::to_string(kinects) +
                                   " Kinects");
  return cloud;
}

void WriteForegroundPcd(const fs::path& file, const ForegroundCloud& cloud) {
  const size_t n = cloud.xyz.size();
  if (cloud.rgb.size() != n || cloud.view.size() != n)
    throw std::invalid_argument("WriteForegroundPcd: xyz, rgb and view differ in length");
  // PCL's own layout for x y z rgb: rgb is a float field holding the bits.
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z rgb view\n"
      "SIZE 4 4 4 4 1\n"
      "TYPE F F F F U\n"
      "COUNT 1 1 1 1 1\n";
  out += "WIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(n) + "\nDATA binary\n";
  const size_t header = out.size();
  out.resize(header + n * 17);
  char* p = out.data() + header;
  for (size_t i = 0; i < n; ++i, p += 17) {
    std::memcpy(p, cloud.xyz[i].data(), 12);
    std::memcpy(p + 12, &cloud.rgb[i], 4);
    p[16] = static_cast<char>(cloud.view[i]);
  }
  internal::WriteFileBytes(file, out.data(), out.size());
}

bool ParseForegroundFileName(const std::string& name, double* host_time) {
  if (name.size() < 7 || name.compare(0, 2, "f-") != 0 ||
      name.compare(name.size() - 4, 4, ".pcd") != 0)
    return false;
  const char* b = name.data() + 2;
  const char* e = name.data() + name.size() - 4;
  for (const char* c = b; c < e; ++c)
    if (!((*c >= '0' && *c <= '9') || *c == '.')) return false;
  const auto r = std::from_chars(b, e, *host_time);
  return r.ec == std::errc() && r.ptr == e;
}

std::string FormatForegroundFileName(double host_time) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "f-%f.pcd", host_time);
  return buf;
}

std::vector<ForegroundFile> ListForegroundClouds(const fs::path& foreground_dir) {
  std::error_code ec;
  if (!fs::is_directory(foreground_dir, ec))
    throw InputError(foreground_dir, "folder not found");
  std::vector<ForegroundFile> files;
  for (const fs::directory_entry& e : fs::directory_iterator(foreground_dir, ec)) {
    double t = 0;
    const std::string name = e.path().filename().string();
    if (ParseForegroundFileName(name, &t)) files.push_back({t, e.path()});
  }
  if (ec) throw InputError(foreground_dir, "cannot be listed: " + ec.message());
  // "listed in time order by name": sort by the parsed time, then the name.
  std::sort(
      files.begin(), files.end(), [](const ForegroundFile& a, const ForegroundFile& b) {
        return a.host_time != b.host_time ? a.host_time < b.host_time : a.file < b.file;
      });
  return files;
}

}  // namespace mkpose
