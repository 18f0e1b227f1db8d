#pragma once
/// The one image type of the pipeline: linear float values, interleaved channels in RGB(A)
/// order, rows top to bottom. No library types leak through it (OpenCV's BGR stays in io).
#include <cassert>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace relight {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;         ///< 1 (grey/mask), 3 (RGB) or 4 (RGBA)
  std::vector<float> data;  ///< width * height * channels values, row-major, top row first
  /// String attributes carried through EXR files (provenance); other formats drop them.
  std::map<std::string, std::string> attributes;

  Image() = default;
  Image(int w, int h, int c, float fill = 0.0f)
      : width(w), height(h), channels(c), data(static_cast<std::size_t>(w) * h * c, fill) {}

  bool empty() const { return data.empty(); }
  std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
  std::size_t index(int x, int y, int c = 0) const {
    assert(x >= 0 && x < width && y >= 0 && y < height && c >= 0 && c < channels);
    return (static_cast<std::size_t>(y) * width + x) * channels + c;
  }
  float& at(int x, int y, int c = 0) { return data[index(x, y, c)]; }
  float at(int x, int y, int c = 0) const { return data[index(x, y, c)]; }
  float* pixel(int x, int y) { return data.data() + index(x, y); }
  const float* pixel(int x, int y) const { return data.data() + index(x, y); }
  bool same_size(const Image& o) const { return width == o.width && height == o.height; }
};

}  // namespace relight
