// io/png.h against OpenCV's PNG reader (imgcodecs, linked to this test only).
#include "mkpose/io/png.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "sequence_fixture.h"

namespace mkpose {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::FreshDir;
using ::testing::HasSubstr;
using testing::InputErrorOf;

ImageU8 Noise(int w, int h, int channels, unsigned seed) {
  ImageU8 im(w, h, channels);
  std::mt19937 rng(seed);
  for (uint8_t& v : im.data) v = static_cast<uint8_t>(rng() & 0xff);
  return im;
}

// Every pixel and channel read back as written, in RGB order (OpenCV reads
// BGR), for grey and colour images of odd sizes.
TEST(Png, OpenCvReadsBackEveryPixel) {
  const fs::path dir = FreshDir("png_roundtrip");
  for (const int channels : {1, 3}) {
    SCOPED_TRACE(channels);
    const ImageU8 im = Noise(37, 23, channels, 7 + channels);
    const fs::path f = dir / ("im" + std::to_string(channels) + ".png");
    WritePng(f, im);
    const cv::Mat m = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(m.empty()) << f;
    ASSERT_EQ(m.type(), channels == 3 ? CV_8UC3 : CV_8UC1);
    ASSERT_EQ(m.cols, im.width);
    ASSERT_EQ(m.rows, im.height);
    int wrong = 0;
    for (int v = 0; v < im.height; ++v)
      for (int u = 0; u < im.width; ++u)
        for (int c = 0; c < channels; ++c) {
          const uint8_t read =
              channels == 3 ? m.at<cv::Vec3b>(v, u)[2 - c] : m.at<uint8_t>(v, u);
          wrong += read != im.at(u, v, c);
        }
    EXPECT_EQ(wrong, 0);
  }
}

TEST(Png, BadImagesAndUnwritablePathsNameTheFile) {
  const fs::path dir = FreshDir("png_errors");
  EXPECT_THAT(InputErrorOf([&] { WritePng(dir / "two.png", ImageU8(4, 4, 2)); }),
              AllOf(HasSubstr("two.png"), HasSubstr("2 channels")));
  ImageU8 short_data(4, 4, 3);
  short_data.data.resize(10);
  EXPECT_THAT(InputErrorOf([&] { WritePng(dir / "short.png", short_data); }),
              AllOf(HasSubstr("short.png"), HasSubstr("4x4 image of 10 bytes")));
  EXPECT_THAT(
      InputErrorOf([&] { WritePng(dir / "no" / "such" / "dir.png", Noise(4, 4, 3, 1)); }),
      HasSubstr("dir.png"));
  EXPECT_FALSE(fs::exists(dir / "two.png"));
  EXPECT_FALSE(fs::exists(dir / "short.png"));
}

}  // namespace
}  // namespace mkpose
