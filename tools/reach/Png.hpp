#pragma once
// The set plots as PNG files (8-bit RGB), through libpng (Debian's libpng-dev) rather than an
// encoder of our own: qrecover-reach --png.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace qrecover::reach {

struct RgbImage {
  std::size_t width = 0;
  std::size_t height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major from the top, 3 bytes a pixel

  RgbImage(std::size_t w, std::size_t h) : width(w), height(h), rgb(w * h * 3, 255) {}
  void set(std::size_t x, std::size_t y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    std::uint8_t* p = &rgb[(y * width + x) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
};

/// The PNG file's bytes; throws std::invalid_argument if the pixels do not fill the image.
std::vector<std::uint8_t> encodePng(const RgbImage& image);
/// Writes the image to `path`; throws std::runtime_error on an I/O failure.
void writePng(const std::filesystem::path& path, const RgbImage& image);

}  // namespace qrecover::reach
