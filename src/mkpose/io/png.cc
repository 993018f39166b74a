#include "mkpose/io/png.h"

#include <png.h>

#include <string>
#include <vector>

#include "mkpose/io/file_internal.h"
#include "mkpose/util/error.h"

namespace mkpose {

void WritePng(const std::filesystem::path& file, const ImageU8& image) {
  if (image.channels != 1 && image.channels != 3)
    throw InputError(file, "cannot be written as PNG: " + std::to_string(image.channels) +
                               " channels (1 or 3 expected)");
  if (image.width <= 0 || image.height <= 0 ||
      image.data.size() !=
          static_cast<size_t>(image.width) * image.height * image.channels)
    throw InputError(file, "cannot be written as PNG: a " + std::to_string(image.width) +
                               "x" + std::to_string(image.height) + " image of " +
                               std::to_string(image.data.size()) + " bytes");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = image.channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
  // One pass into a buffer of libpng's upper bound on the encoded size (a
  // first call with no buffer would compress the image only to measure it).
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(png);
  std::vector<unsigned char> bytes(size);
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.data.data(), 0,
                                 nullptr))
    throw InputError(file, std::string("cannot be encoded as PNG: ") + png.message);
  internal::WriteFileBytes(file, bytes.data(), size);
}

}  // namespace mkpose
