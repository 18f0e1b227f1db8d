// Bracket alignment (math/mtb.h) against OpenCV's AlignMTB on the same pictures, and ghost
// removal (math/deghost.h) through the merge: a patch that moves between brackets comes out
// as in the reference exposure.
#include <doctest/doctest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <random>
#include <vector>

#include "math/deghost.h"
#include "math/mtb.h"
#include "stages/hdr_merge.h"

using namespace relight;

namespace {

// A textured radiance map with blobs; pictures of it at `exposure`, shifted by (dx, dy).
double radiance(double x, double y) {
  return 0.2 + 0.15 * std::sin(0.11 * x) * std::cos(0.07 * y) +
         0.4 * (std::hypot(x - 50, y - 40) < 18) + 0.3 * (std::hypot(x - 120, y - 70) < 25);
}

Image picture(int w, int h, double exposure, int dx, int dy, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 0.8);
  Image im(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const double v = std::pow(std::min(1.0, radiance(x - dx, y - dy) * exposure), 1 / 2.2);
        im.at(x, y, c) = static_cast<float>(std::clamp(std::round(255 * v + n(rng)), 0.0, 255.0) / 255);
      }
  return im;
}

// OpenCV's calculateShift takes grey 8-bit pictures (AlignMTB::process converts with
// cvtColor BGR2GRAY): the same weights as ours.
cv::Mat grey8(const Image& im) {
  cv::Mat m(im.height, im.width, CV_8UC3);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c)
        m.at<cv::Vec3b>(y, x)[2 - c] = static_cast<unsigned char>(std::lround(im.at(x, y, c) * 255));
  cv::Mat g;
  cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  return g;
}

}  // namespace

TEST_CASE("MTB shifts match OpenCV's AlignMTB and the true shift across exposures") {
  const Image ref = picture(200, 150, 1.0, 0, 0, 1);
  const int shifts[][2] = {{3, -2}, {-7, 5}, {0, 0}, {5, 4}};
  const double exposures[] = {0.25, 1.5, 0.5, 0.8};  // brighter ones clip the blobs
  for (int i = 0; i < 4; ++i) {
    CAPTURE(i);
    const Image mov = picture(200, 150, exposures[i], shifts[i][0], shifts[i][1], 10 + i);
    // 4 levels (shifts up to 15 px) for both: a 200 x 150 picture's 6-level top is 6 x 4.
    const auto ours = math::mtb_shift(ref, mov, 4);
    const cv::Point cv = cv::createAlignMTB(4)->calculateShift(grey8(ref), grey8(mov));
    // Ours reads the moving picture at (x - dx, y - dy): the negated content shift.
    CHECK(ours[0] == -shifts[i][0]);
    CHECK(ours[1] == -shifts[i][1]);
    CHECK(std::abs(ours[0] - cv.x) <= 1);
    CHECK(std::abs(ours[1] - cv.y) <= 1);
  }
}

TEST_CASE("aligned merge of shifted brackets is sharp, unaligned is not") {
  const double ex[] = {0.5, 1.0, 2.0};
  std::vector<Image> im = {picture(160, 120, ex[0], 4, 0, 2), picture(160, 120, ex[1], 0, 0, 3),
                           picture(160, 120, ex[2], -3, 2, 4)};
  std::vector<stages::HdrBracket> br;
  for (int k = 0; k < 3; ++k) br.push_back({&im[static_cast<std::size_t>(k)], ex[k]});
  stages::HdrMergeOptions opt;
  opt.response = {math::ResponseCurve::gamma, 2.2, {}};
  auto error = [&](const stages::HdrMergeResult& r) {
    double e = 0;
    int n = 0;
    for (int y = 20; y < 100; ++y)
      for (int x = 20; x < 140; ++x, ++n) e += std::abs(r.radiance.at(x, y, 1) - radiance(x, y));
    return e / n;
  };
  const double before = error(stages::merge_hdr(br, opt));
  for (int k = 0; k < 3; ++k) opt.shifts.push_back(math::mtb_shift(im[1], im[static_cast<std::size_t>(k)]));
  CHECK(opt.shifts[0] == std::array<int, 2>{-4, 0});
  CHECK(opt.shifts[2] == std::array<int, 2>{3, -2});
  const double after = error(stages::merge_hdr(br, opt));
  CHECK(after < 0.5 * before);
  CHECK(after < 0.01);
}

TEST_CASE("a moving patch is taken from the reference exposure when deghosting") {
  const int w = 120, h = 80;
  const double ex[] = {0.5, 1.0, 2.0};
  std::vector<Image> im;
  for (int k = 0; k < 3; ++k) {
    Image b = picture(w, h, ex[k], 0, 0, 20 + k);
    // A dark person stands at x = 20 + 30 k: a different place in every bracket.
    for (int y = 30; y < 50; ++y)
      for (int x = 20 + 30 * k; x < 36 + 30 * k; ++x)
        for (int c = 0; c < 3; ++c)
          b.at(x, y, c) = static_cast<float>(std::round(255 * std::pow(0.02 * ex[k], 1 / 2.2)) / 255);
    im.push_back(std::move(b));
  }
  std::vector<stages::HdrBracket> br;
  std::vector<const Image*> ims;
  for (int k = 0; k < 3; ++k) {
    br.push_back({&im[static_cast<std::size_t>(k)], ex[k]});
    ims.push_back(&im[static_cast<std::size_t>(k)]);
  }
  stages::HdrMergeOptions opt;
  opt.response = {math::ResponseCurve::gamma, 2.2, {}};
  const math::GhostMap g = math::detect_ghosts(ims, ex, {}, opt.response, {});
  CHECK(g.reference == 1);
  opt.ghosts = &g.bits;
  const auto r = stages::merge_hdr(br, opt);
  stages::HdrMergeOptions no_ghosts;
  no_ghosts.response = opt.response;
  // The control merges log radiances with the hat weight alone: the default merge's t^2
  // weights already trust the shortest bracket (where the patch is at x = 25) 16x less than
  // the longest (0.7% off instead of over 8%), which would hide that the brackets hold a
  // ghost at all.
  no_ghosts.domain = stages::HdrDomain::log;
  no_ghosts.noise_power = 0.0;
  no_ghosts.exposure_power = 0.0;
  const auto plain = stages::merge_hdr(br, no_ghosts);
  // Where the patch was in brackets 0 and 2 (not the reference) the background comes back.
  for (int x : {25, 85}) {
    const double truth = radiance(x, 40);
    CHECK(std::abs(r.radiance.at(x, 40, 1) - truth) < 0.03 * truth);
    CHECK(std::abs(plain.radiance.at(x, 40, 1) - truth) > 0.08 * truth);
    CHECK((static_cast<int>(r.flags.at(x, 40)) & stages::kHdrGhost) != 0);
  }
  // The reference's own patch stays (moving content from one exposure).
  CHECK(r.radiance.at(55, 40, 1) < 0.05);
  // Static background is not called a ghost: a small ghosted fraction.
  const double fraction = static_cast<double>(g.ghosted_pixels) / (w * h);
  CHECK(fraction > 0.05);
  CHECK(fraction < 0.25);
}
