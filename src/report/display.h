#pragma once
/// Display images and colours for the run report: linear or display-encoded images made 8-bit
/// sRGB (with an automatic exposure for HDR maps), box down-scaling, the viridis colour map of
/// the weights heat strip and the distinct label colours of masks and light groups.
#include <array>
#include <cstdint>
#include <string>

#include "math/image.h"
#include "report/encode.h"

namespace relight::report {

/// A display image of `image`: values that are already display-encoded (8/16-bit files) are
/// taken as they are, linear float values (EXR, HDR) are multiplied by `scale` and sRGB-encoded.
/// 1 channel is shown as grey, 4 drop alpha. Values are clamped to [0, 1]; NaN becomes 0.
Rgb8 to_display(const Image& image, bool linear, double scale);

/// A scale for `to_display` of a linear HDR image: the 99th percentile of luminance maps to 1
/// (1 when the image is black).
double auto_exposure(const Image& linear);

/// Box-filtered copy of `image` no wider than `max_width` and no taller than `max_height`
/// (aspect kept); `image` itself when it already fits.
Rgb8 downscale(const Rgb8& image, int max_width, int max_height);

/// The viridis colour map (matplotlib's, 9 stops interpolated linearly in sRGB) at t in [0, 1]
/// (clamped), as sRGB bytes.
std::array<std::uint8_t, 3> viridis(double t);

/// viridis() as a CSS linear-gradient() from left (0) to right (1).
std::string viridis_css_gradient();

/// Linear RGB in [0, 1] (clamped; NaN as 0) as a CSS "rgb(R,G,B)" of sRGB bytes.
std::string css_colour(double r, double g, double b);

/// The k-th of a sequence of distinct colours (steps of the golden ratio round the hue wheel),
/// as linear RGB bright enough to show over a dark env map.
std::array<double, 3> palette(std::size_t k);

}  // namespace relight::report
