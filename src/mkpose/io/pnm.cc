#include "mkpose/io/pnm.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "mkpose/io/file_internal.h"
#include "mkpose/io/kinect.h"
#include "mkpose/util/error.h"

namespace mkpose {

namespace fs = std::filesystem;

namespace internal {

std::string NotARegularFile(const fs::path& file) {
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (fs::is_regular_file(st)) return "";
  if (fs::is_directory(st)) return "is a folder, not a file";
  if (!fs::exists(st)) {
    // A symbolic link whose target is missing, or a loop of links.
    if (fs::is_symlink(fs::symlink_status(file, ec)))
      return "is a symbolic link to no file (missing, or a loop)";
    return "file not found";
  }
  return "is not a regular file (a FIFO, a socket or a device)";
}

std::string Printable(const std::string& text, size_t max_chars) {
  std::string out;
  for (size_t i = 0; i < text.size() && i < max_chars; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02X", c);
      out += hex;
    }
  }
  if (text.size() > max_chars) out += "...";
  return out;
}

void RequireRegularFile(const fs::path& file) {
  const std::string why = NotARegularFile(file);
  if (!why.empty()) throw InputError(file, why);
}

std::string ReadFileBytes(const fs::path& file, size_t max_bytes) {
  std::error_code ec;
  RequireRegularFile(file);
  const uintmax_t size = fs::file_size(file, ec);
  if (ec) throw InputError(file, "cannot read its size: " + ec.message());
  if (size > max_bytes)
    throw InputError(file, "is " + std::to_string(size) + " bytes, more than the " +
                               std::to_string(max_bytes) + " expected");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot be opened");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<uintmax_t>(in.gcount()) != size) throw InputError(file, "short read");
  return bytes;
}

void WriteFileBytes(const fs::path& file, const void* data, size_t size) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) throw InputError(file, "cannot be written");
  const size_t n = std::fwrite(data, 1, size, f);
  const bool closed = std::fclose(f) == 0;
  if (n != size || !closed) throw InputError(file, "write failed (disk full?)");
}

}  // namespace internal

namespace {

struct PnmHeader {
  char magic = 0;  // '5' or '6'
  long width = 0, height = 0, maxval = 0;
  size_t data_offset = 0;
};

// Netpbm header: "P5", then width, height and maxval as decimal numbers
// separated by any whitespace, with '#' comments to the end of a line allowed
// between them, then exactly one whitespace byte before the samples.
PnmHeader ParseHeader(const std::string& b, const std::string& name) {
  PnmHeader h;
  if (b.size() < 2 || b[0] != 'P' || (b[1] != '5' && b[1] != '6'))
    throw InputError(name, "not a binary PGM/PPM file (magic is not P5 or P6)");
  h.magic = b[1];
  size_t i = 2;
  long* fields[3] = {&h.width, &h.height, &h.maxval};
  const char* field_names[3] = {"width", "height", "maxval"};
  for (int f = 0; f < 3; ++f) {
    // Whitespace and comments before each number; at least one whitespace.
    bool separated = false;
    while (i < b.size()) {
      const char c = b[i];
      if (c == '#') {
        while (i < b.size() && b[i] != '\n' && b[i] != '\r') ++i;
        separated = true;
      } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' ||
                 c == '\f') {
        ++i;
        separated = true;
      } else {
        break;
      }
    }
    if (i >= b.size()) throw InputError(name, "truncated header");
    if (!separated || b[i] < '0' || b[i] > '9')
      throw InputError(name,
                       std::string("malformed header: expected the ") + field_names[f]);
    long v = 0;
    while (i < b.size() && b[i] >= '0' && b[i] <= '9') {
      v = v * 10 + (b[i] - '0');
      if (v > 1000000)
        throw InputError(name, std::string("header ") + field_names[f] + " is too large");
      ++i;
    }
    // "64a": the number ends in something that is neither whitespace nor a
    // comment (the maxval is checked for its one whitespace below).
    if (f < 2 && i < b.size() && b[i] != '#' && b[i] != ' ' && b[i] != '\t' &&
        b[i] != '\n' && b[i] != '\r' && b[i] != '\v' && b[i] != '\f')
      throw InputError(name, std::string("malformed header: the ") + field_names[f] +
                                 " is not a decimal number");
    *fields[f] = v;
  }
  if (i >= b.size()) throw InputError(name, "truncated header (no data)");
  const char c = b[i];
  if (c != ' ' && c != '\t' && c != '\n' && c != '\r' && c != '\v' && c != '\f')
    throw InputError(name, "malformed header: no whitespace after maxval");
  h.data_offset = i + 1;
  return h;
}

void CheckHeader(const PnmHeader& h, const std::string& name, char magic, int width,
                 int height, long maxval) {
  if (h.magic != magic)
    throw InputError(name, std::string("magic is P") + h.magic + ", expected P" + magic);
  if (h.width != width || h.height != height)
    throw InputError(name, "image is " + std::to_string(h.width) + "x" +
                               std::to_string(h.height) + ", expected " +
                               std::to_string(width) + "x" + std::to_string(height));
  if (h.maxval != maxval)
    throw InputError(name, "maxval is " + std::to_string(h.maxval) + ", expected " +
                               std::to_string(maxval));
}

void CheckDataSize(const std::string& b, const PnmHeader& h, size_t expected,
                   const std::string& name) {
  const size_t have = b.size() - h.data_offset;
  if (have < expected)
    throw InputError(name, "truncated: " + std::to_string(have) +
                               " data bytes, expected " + std::to_string(expected));
  if (have > expected)
    throw InputError(name, "oversized: " + std::to_string(have - expected) +
                               " bytes after the image data");
}

// Largest file any reader takes: a 16-bit 8192x8192 image plus a header.
constexpr size_t kMaxImageBytes = size_t{8192} * 8192 * 3 + 4096;

std::string Header(const char* magic, int w, int h, int maxval) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s %d %d %d\n", magic, w, h, maxval);
  return buf;
}

void WriteWithHeader(const fs::path& file, const std::string& header, const void* data,
                     size_t size) {
  std::string bytes = header;
  bytes.append(static_cast<const char*>(data), size);
  internal::WriteFileBytes(file, bytes.data(), bytes.size());
}

}  // namespace

ImageU16 ParseRawDepthPgm(const std::string& bytes, const std::string& name, int width,
                          int height) {
  const PnmHeader h = ParseHeader(bytes, name);
  CheckHeader(h, name, '5', width, height, 65535);
  const size_t n = static_cast<size_t>(width) * height;
  CheckDataSize(bytes, h, 2 * n, name);
  ImageU16 raw(width, height);
  const uint8_t* p = reinterpret_cast<const uint8_t*>(bytes.data()) + h.data_offset;
  uint16_t max_value = 0;
  for (size_t i = 0; i < n; ++i) {
    // Little-endian: fakenect writes the host's uint16 as they are.
    const uint16_t v = static_cast<uint16_t>(p[2 * i] | (p[2 * i + 1] << 8));
    raw.data[i] = v;
    max_value = v > max_value ? v : max_value;
  }
  if (max_value > kRawDepthInvalid)
    throw InputError(name, "has samples above 2047 (" + std::to_string(max_value) +
                               "): not 11-bit depth, or big-endian (fakenect writes "
                               "little-endian)");
  return raw;
}

ImageU8 ParsePnm8(const std::string& bytes, const std::string& name, int width,
                  int height, int channels) {
  const PnmHeader h = ParseHeader(bytes, name);
  CheckHeader(h, name, channels == 3 ? '6' : '5', width, height, 255);
  const size_t n = static_cast<size_t>(width) * height * channels;
  CheckDataSize(bytes, h, n, name);
  ImageU8 image(width, height, channels);
  std::memcpy(image.data.data(), bytes.data() + h.data_offset, n);
  return image;
}

ImageU16 ParseRawDepthPacked(const std::string& bytes, const std::string& name, int width,
                             int height) {
  const size_t n = static_cast<size_t>(width) * height;
  const size_t expected = n * 11 / 8;
  if (bytes.size() < expected)
    throw InputError(name, "truncated: " + std::to_string(bytes.size()) +
                               " bytes, expected " + std::to_string(expected) +
                               " (raw11_packed " + std::to_string(width) + "x" +
                               std::to_string(height) + ")");
  if (bytes.size() > expected)
    throw InputError(name, "oversized: " + std::to_string(bytes.size()) +
                               " bytes, expected " + std::to_string(expected) +
                               " (raw11_packed has no header)");
  ImageU16 raw(width, height);
  UnpackRaw11(reinterpret_cast<const uint8_t*>(bytes.data()), n, raw.data.data());
  return raw;
}

ImageU16 ReadRawDepthPgm(const fs::path& file, int width, int height) {
  return ParseRawDepthPgm(internal::ReadFileBytes(file, kMaxImageBytes), file.string(),
                          width, height);
}

void WriteRawDepthPgm(const fs::path& file, const ImageU16& raw) {
  std::vector<uint8_t> le(raw.data.size() * 2);
  for (size_t i = 0; i < raw.data.size(); ++i) {
    le[2 * i] = static_cast<uint8_t>(raw.data[i] & 0xff);
    le[2 * i + 1] = static_cast<uint8_t>(raw.data[i] >> 8);
  }
  WriteWithHeader(file, Header("P5", raw.width, raw.height, 65535), le.data(), le.size());
}

ImageU16 ReadRawDepthPacked(const fs::path& file, int width, int height) {
  return ParseRawDepthPacked(internal::ReadFileBytes(file, kMaxImageBytes), file.string(),
                             width, height);
}

void WriteRawDepthPacked(const fs::path& file, const ImageU16& raw) {
  const std::vector<uint8_t> packed = PackRaw11(raw.data.data(), raw.data.size());
  internal::WriteFileBytes(file, packed.data(), packed.size());
}

ImageU8 ReadPgm8(const fs::path& file, int width, int height) {
  return ParsePnm8(internal::ReadFileBytes(file, kMaxImageBytes), file.string(), width,
                   height, 1);
}

void WritePgm8(const fs::path& file, const ImageU8& image) {
  WriteWithHeader(file, Header("P5", image.width, image.height, 255), image.data.data(),
                  image.data.size());
}

ImageU8 ReadPpm(const fs::path& file, int width, int height) {
  return ParsePnm8(internal::ReadFileBytes(file, kMaxImageBytes), file.string(), width,
                   height, 3);
}

void WritePpm(const fs::path& file, const ImageU8& rgb) {
  WriteWithHeader(file, Header("P6", rgb.width, rgb.height, 255), rgb.data.data(),
                  rgb.data.size());
}

}  // namespace mkpose
