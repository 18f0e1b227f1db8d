#pragma once
/// Resizing object images (not lat-long maps: math::resample_latlong weighs by solid angle).
/// Pixel (x, y) of a W x H image covers the square [x, x + 1) x [y, y + 1); an image resized
/// to w x h maps that rectangle onto [0, w) x [0, h). Values are linear radiance (or mask
/// coverage): resize only after linearisation, never gamma-encoded code values.
#include "math/image.h"

namespace relight::math {

/// The size of an n-pixel extent at image scale `scale` (in (0, 1], asserted): round(n s), at
/// least 1. 64 -> 32 and 65 -> 33 at 0.5; n at 1.
int scaled_extent(int n, double scale);

/// Exact box filter (area averaging) of `image` to `width` x `height` (each >= 1): every output
/// pixel is the mean of the input over its footprint, partial pixels weighted by the overlapped
/// area (cv::INTER_AREA for any, also non-integer, factor). A constant image stays constant,
/// and sum(out) (W / w) (H / h) = sum(in) (radiant energy is preserved). Same size: a copy,
/// bit for bit. Every channel alike; attributes are kept.
Image resize_area(const Image& image, int width, int height);

/// resize_area to scaled_extent(W, scale) x scaled_extent(H, scale); scale 1 is a copy, bit for
/// bit.
Image scale_area(const Image& image, double scale);

/// Bilinear resampling of `image` to `width` x `height` (each >= 1), pixel centres aligned
/// (output pixel x samples the input at (x + 0.5) W / w - 0.5, as cv::INTER_LINEAR), edges
/// clamped. For comparing a reduced image with a full-resolution reference: the error then
/// includes what the resolution lost. Same size: a copy, bit for bit.
Image resize_bilinear(const Image& image, int width, int height);

}  // namespace relight::math
