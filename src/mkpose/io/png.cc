#include "mkpose/io/png.h"

#include <png.h>

#include <cstdlib>
#include <memory>
#include <string>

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
  png_alloc_size_t size = 0;
  // First the size, then the bytes (libpng's simplified API).
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.data.data(), 0, nullptr))
    throw InputError(file, std::string("cannot be encoded as PNG: ") + png.message);
  std::unique_ptr<char[]> bytes(new char[size]);
  if (!png_image_write_to_memory(&png, bytes.get(), &size, 0, image.data.data(), 0,
                                 nullptr))
    throw InputError(file, std::string("cannot be encoded as PNG: ") + png.message);
  internal::WriteFileBytes(file, bytes.get(), size);
}

}  // namespace mkpose
