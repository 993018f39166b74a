#include "mkpose/io/pnm.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <random>

#include "mkpose/io/kinect.h"
#include "mkpose/util/error.h"
#include "sequence_fixture.h"

namespace mkpose {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::FreshDir;
using ::testing::HasSubstr;

std::string ReadAll(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)),
                     std::istreambuf_iterator<char>());
}
void WriteAll(const fs::path& f, const std::string& s) {
  std::ofstream(f, std::ios::binary) << s;
}
using testing::InputErrorOf;

ImageU16 RandomRaw(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  ImageU16 raw(w, h);
  for (auto& v : raw.data) v = static_cast<uint16_t>(rng() % 2048);
  return raw;
}

TEST(RawDepthPgm, FakenectLayoutLittleEndianAndRoundTrip) {
  const fs::path dir = FreshDir("pnm_depth");
  ImageU16 raw = RandomRaw(64, 48, 1);
  raw.at(0, 0) = 0x0258;  // 600
  WriteRawDepthPgm(dir / "d.pgm", raw);
  const std::string bytes = ReadAll(dir / "d.pgm");
  const std::string header = "P5 64 48 65535\n";
  ASSERT_EQ(bytes.size(), header.size() + 64 * 48 * 2);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  EXPECT_EQ(static_cast<uint8_t>(bytes[header.size()]), 0x58);  // low byte first
  EXPECT_EQ(static_cast<uint8_t>(bytes[header.size() + 1]), 0x02);
  EXPECT_EQ(ReadRawDepthPgm(dir / "d.pgm", 64, 48).data, raw.data);
}

TEST(RawDepthPgm, AcceptsHeaderWhitespaceAndComments) {
  const std::string samples(8 * 2 * 2, '\0');
  for (const std::string header :
       {"P5 8 2 65535\n", "P5\n8 2\n65535\n", "P5\t8\t2\t65535 ", "P5\r\n8 2\r\n65535\n",
        "P5\n# written by fakenect\n8 2\n# max\n65535\n", "P5 8 # width\n2 65535\n"}) {
    SCOPED_TRACE(header);
    const ImageU16 r = ParseRawDepthPgm(header + samples, "x.pgm", 8, 2);
    EXPECT_EQ(r.width, 8);
    EXPECT_EQ(r.height, 2);
  }
}

TEST(RawDepthPgm, RejectsBadFilesWithClearErrors) {
  const fs::path dir = FreshDir("pnm_bad");
  const fs::path f = dir / "d-1.000000-1.pgm";
  const std::string data(8 * 2 * 2, '\0');
  const struct {
    std::string bytes, expect;
  } cases[] = {
      {"P2 8 2 65535\n" + data, "not a binary PGM"},
      {"P6 8 2 65535\n" + data, "magic is P6, expected P5"},
      {"P5 8 3 65535\n" + data, "image is 8x3, expected 8x2"},
      {"P5 8 2 255\n" + data, "maxval is 255, expected 65535"},
      {"P5 8 2 65535\n" + data.substr(1), "truncated"},
      {"P5 8 2 65535\n" + data + "xx", "oversized"},
      {"P5 8 2", "truncated header"},
      {"P5 8 2 65535", "truncated header"},
      {"P5 8x2 65535\n" + data, "malformed header: the width is not a decimal number"},
      {"P5 8 2a 65535\n" + data, "malformed header: the height is not a decimal number"},
      {"", "not a binary PGM"},
      // Big-endian samples (a generic PGM writer): 600 reads as 22530.
      {"P5 8 2 65535\n" + std::string("\x02\x58", 2) + data.substr(2), "above 2047"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.expect);
    WriteAll(f, c.bytes);
    EXPECT_THAT(InputErrorOf([&] { ReadRawDepthPgm(f, 8, 2); }),
                AllOf(HasSubstr(f.string()), HasSubstr(c.expect)));
  }
  EXPECT_THAT(InputErrorOf([&] { ReadRawDepthPgm(dir / "missing.pgm", 8, 2); }),
              HasSubstr("not found"));
}

// Something other than a file where a file should be is named for what it
// is, not reported as missing.
TEST(RawDepthPgm, WhatStandsInPlaceOfTheFileIsNamed) {
  const fs::path dir = FreshDir("pnm_not_a_file");
  fs::create_directories(dir / "folder.pgm");
  ASSERT_EQ(mkfifo((dir / "fifo.pgm").c_str(), 0600), 0);
  fs::create_symlink(dir / "nowhere.pgm", dir / "dangling.pgm");
  fs::create_symlink(dir / "loop_b.pgm", dir / "loop_a.pgm");
  fs::create_symlink(dir / "loop_a.pgm", dir / "loop_b.pgm");
  const struct {
    const char* name;
    const char* why;
  } cases[] = {
      {"missing.pgm", "file not found"},
      {"folder.pgm", "is a folder, not a file"},
      {"fifo.pgm", "is not a regular file (a FIFO, a socket or a device)"},
      {"dangling.pgm", "is a symbolic link to no file"},
      {"loop_a.pgm", "is a symbolic link to no file"},
  };
  for (const auto& c : cases)
    EXPECT_THAT(InputErrorOf([&] { ReadRawDepthPgm(dir / c.name, 4, 2); }),
                HasSubstr((dir / c.name).string() + ": " + c.why))
        << c.name;
}

TEST(RawDepthPacked, BitLayoutAndRoundTrip) {
  // FORMAT.md: pixel 0 = byte0 << 3 | byte1 >> 5.
  uint16_t raw[8] = {0x7ff, 0, 0x555, 0x2aa, 1, 0x400, 600, 1000};
  const std::vector<uint8_t> packed = PackRaw11(raw, 8);
  ASSERT_EQ(packed.size(), 11u);
  EXPECT_EQ((packed[0] << 3) | (packed[1] >> 5), 0x7ff);
  EXPECT_EQ(packed[0], 0xff);
  EXPECT_EQ(packed[1], 0xe0);  // 3 low bits of pixel 0, then 5 zero bits of pixel 1
  uint16_t back[8];
  UnpackRaw11(packed.data(), 8, back);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(back[i], raw[i]) << i;

  const fs::path dir = FreshDir("pnm_packed");
  const ImageU16 image = RandomRaw(64, 48, 2);
  WriteRawDepthPacked(dir / "d.raw", image);
  EXPECT_EQ(fs::file_size(dir / "d.raw"), 64u * 48 * 11 / 8);
  EXPECT_EQ(ReadRawDepthPacked(dir / "d.raw", 64, 48).data, image.data);
  // Odd pixel counts (a tail of fewer than 8) too.
  const ImageU16 odd = RandomRaw(13, 1, 3);
  std::vector<uint16_t> odd_back(13);
  UnpackRaw11(PackRaw11(odd.data.data(), 13).data(), 13, odd_back.data());
  EXPECT_EQ(odd_back, odd.data);
}

TEST(RawDepthPacked, FullFrameSizeAndBadSizes) {
  const fs::path dir = FreshDir("pnm_packed_bad");
  const ImageU16 image = RandomRaw(640, 480, 4);
  WriteRawDepthPacked(dir / "d.raw", image);
  EXPECT_EQ(fs::file_size(dir / "d.raw"), 422400u);
  EXPECT_EQ(ReadRawDepthPacked(dir / "d.raw", 640, 480).data, image.data);
  WriteAll(dir / "short.raw", std::string(422399, '\0'));
  EXPECT_THAT(InputErrorOf([&] { ReadRawDepthPacked(dir / "short.raw", 640, 480); }),
              AllOf(HasSubstr("short.raw"), HasSubstr("truncated")));
  WriteAll(dir / "long.raw", std::string(422401, '\0'));
  EXPECT_THAT(InputErrorOf([&] { ReadRawDepthPacked(dir / "long.raw", 640, 480); }),
              AllOf(HasSubstr("long.raw"), HasSubstr("oversized")));
}

TEST(Pgm8AndPpm, RoundTripAndHeaders) {
  const fs::path dir = FreshDir("pnm_8");
  ImageU8 gray(10, 4);
  ImageU8 rgb(10, 4, 3);
  for (size_t i = 0; i < gray.data.size(); ++i)
    gray.data[i] = static_cast<uint8_t>(i * 7);
  for (size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = static_cast<uint8_t>(i * 3);
  WritePgm8(dir / "b.pgm", gray);
  WritePpm(dir / "r.ppm", rgb);
  EXPECT_EQ(ReadAll(dir / "b.pgm").substr(0, 12), "P5 10 4 255\n");
  EXPECT_EQ(ReadAll(dir / "r.ppm").substr(0, 12), "P6 10 4 255\n");
  EXPECT_EQ(ReadPgm8(dir / "b.pgm", 10, 4).data, gray.data);
  const ImageU8 r = ReadPpm(dir / "r.ppm", 10, 4);
  EXPECT_EQ(r.channels, 3);
  EXPECT_EQ(r.data, rgb.data);
  EXPECT_THAT(InputErrorOf([&] { ReadPgm8(dir / "r.ppm", 10, 4); }),
              HasSubstr("magic is P6"));
  EXPECT_THAT(InputErrorOf([&] { ReadPpm(dir / "b.pgm", 10, 4); }),
              HasSubstr("magic is P5"));
  EXPECT_THAT(InputErrorOf([&] { ReadPgm8(dir / "b.pgm", 10, 5); }),
              HasSubstr("image is 10x4, expected 10x5"));
}

}  // namespace
}  // namespace mkpose
