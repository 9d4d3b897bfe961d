// qrecover-reach --png's files: what libpng reads back is the image that was written.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "tools/reach/Png.hpp"

namespace qrecover::reach {
namespace {

RgbImage gradient(std::size_t width, std::size_t height) {
  RgbImage image(width, height);
  for (std::size_t y = 0; y < height; ++y) {
    for (std::size_t x = 0; x < width; ++x) {
      image.set(x, y, static_cast<std::uint8_t>(x * 7), static_cast<std::uint8_t>(y * 13),
                static_cast<std::uint8_t>((x + y) % 256));
    }
  }
  return image;
}

std::vector<std::uint8_t> decode(const std::vector<std::uint8_t>& bytes, png_image& header) {
  header = png_image{};
  header.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&header, bytes.data(), bytes.size()) == 0) {
    return {};
  }
  header.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(header));
  if (png_image_finish_read(&header, nullptr, rgb.data(), 0, nullptr) == 0) {
    return {};
  }
  return rgb;
}

TEST(Png, ReadsBackAsTheImageWritten) {
  const RgbImage image = gradient(37, 21);
  png_image header{};
  const std::vector<std::uint8_t> rgb = decode(encodePng(image), header);
  EXPECT_EQ(header.width, 37U);
  EXPECT_EQ(header.height, 21U);
  EXPECT_EQ(rgb, image.rgb);
}

TEST(Png, TheFileHoldsTheSameBytesAsTheEncoding) {
  const RgbImage image = gradient(16, 9);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("qrecover-png-test-" + std::to_string(::getpid()));
  writePng(path, image);
  png_image header{};
  header.version = PNG_IMAGE_VERSION;
  ASSERT_NE(png_image_begin_read_from_file(&header, path.c_str()), 0) << header.message;
  header.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(header));
  ASSERT_NE(png_image_finish_read(&header, nullptr, rgb.data(), 0, nullptr), 0) << header.message;
  std::filesystem::remove(path);
  EXPECT_EQ(rgb, image.rgb);
}

TEST(Png, AnUnwritablePathAndABadImageAreErrors) {
  EXPECT_THROW(writePng("/nonexistent-dir/x.png", gradient(2, 2)), std::runtime_error);
  RgbImage torn(4, 4);
  torn.rgb.resize(5);
  EXPECT_THROW(encodePng(torn), std::invalid_argument);
}

}  // namespace
}  // namespace qrecover::reach
