#pragma once
/// Median-threshold-bitmap alignment (Ward, JGT 2003; the algorithm of OpenCV's AlignMTB):
/// each picture's grey image is thresholded at its median, so pictures of different exposure
/// give the same bitmap; the translation that minimises the XOR of two bitmaps (leaving out
/// pixels within `exclude` codes of the median) is searched coarse to fine over a pyramid, one
/// pixel at each of `max_bits` levels, so shifts reach +-(2^max_bits - 1) pixels (fewer
/// levels for a small picture: the coarsest keeps 16 pixels on its short side).
#include <array>

#include "math/image.h"

namespace relight::math {

/// The translation (dx, dy) that aligns `moving` to `reference`: moving read at
/// (x - dx, y - dy) matches reference at (x, y). Both pictures the same size, stored values in
/// [0, 1], 1-4 channels (grey = 0.299 R + 0.587 G + 0.114 B, as 8-bit codes).
std::array<int, 2> mtb_shift(const Image& reference, const Image& moving, int max_bits = 6,
                             int exclude = 4);

}  // namespace relight::math
