#include "tools/reach/Png.hpp"

#include <png.h>

#include <stdexcept>
#include <string>

namespace qrecover::reach {
namespace {

// libpng's simplified API: one call per image, errors in the struct's message, no longjmp.
png_image describe(const RgbImage& image) {
  png_image header{};
  header.version = PNG_IMAGE_VERSION;
  header.width = static_cast<png_uint_32>(image.width);
  header.height = static_cast<png_uint_32>(image.height);
  header.format = PNG_FORMAT_RGB;
  return header;
}

void check(const RgbImage& image) {
  if (image.width == 0 || image.height == 0 || image.rgb.size() != image.width * image.height * 3) {
    throw std::invalid_argument("png: an image of " + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + " pixels needs " +
                                std::to_string(image.width * image.height * 3) + " bytes, has " +
                                std::to_string(image.rgb.size()));
  }
}

}  // namespace

std::vector<std::uint8_t> encodePng(const RgbImage& image) {
  check(image);
  png_image header = describe(image);
  png_alloc_size_t size = 0;
  if (png_image_write_to_memory(&header, nullptr, &size, 0, image.rgb.data(), 0, nullptr) == 0) {
    throw std::runtime_error(std::string("png: ") + header.message);
  }
  std::vector<std::uint8_t> bytes(size);
  if (png_image_write_to_memory(&header, bytes.data(), &size, 0, image.rgb.data(), 0, nullptr) ==
      0) {
    throw std::runtime_error(std::string("png: ") + header.message);
  }
  bytes.resize(size);
  return bytes;
}

void writePng(const std::filesystem::path& path, const RgbImage& image) {
  check(image);
  png_image header = describe(image);
  if (png_image_write_to_file(&header, path.c_str(), 0, image.rgb.data(), 0, nullptr) == 0) {
    throw std::runtime_error("cannot write " + path.string() + ": " + header.message);
  }
}

}  // namespace qrecover::reach
