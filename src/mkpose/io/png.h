// PNG files for the pictures mkpose writes (a results folder's
// views/color_k<k>.png), with libpng. OpenCV's imgcodecs would do it too, but
// it loads some 140 shared libraries (DICOM, GDAL, OpenEXR, ...) at every start
// of the binary for this one call (tests/io/png_test.cc keeps it as the
// reference reader).
#pragma once

#include <filesystem>

#include "mkpose/util/image.h"

namespace mkpose {

// Writes a grey (1 channel) or RGB (3 channels) 8-bit image. Throws
// InputError naming the file when the image is not one of those or the file
// cannot be written.
void WritePng(const std::filesystem::path& file, const ImageU8& image);

}  // namespace mkpose
