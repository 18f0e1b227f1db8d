#include "stages/stack.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <optional>

#include "artifacts/stack_writer.h"
#include "base/error.h"
#include "base/parallel.h"
#include "io/image_io.h"
#include "math/resize.h"
#include "stages/background.h"
#include "stages/image_scale.h"
#include "stages/params.h"
#include "stages/progress.h"
#include "stages/shared_params.h"

namespace relight::stages {

using artifacts::object_pixels;
using artifacts::Stack;
using artifacts::pack_image_row;
using artifacts::StackWriter;
using artifacts::write_pixel_list;

void linearise_gamma(Image& image, double gamma) {
  assert(gamma > 0);
  const float g = static_cast<float>(gamma);
  for (float& v : image.data) v = v > 0.0f ? std::pow(v, g) : 0.0f;
}

Stack map_stack_input(const StageIO& io) {
  const auto& pixels = io.input_list("pixels");
  if (pixels.size() > 1)
    fail("stack: input 'pixels' takes one pixel list, found {}", pixels.size());
  return Stack::map_file(io.input("stack"), pixels.empty()
                                                ? std::nullopt
                                                : std::optional<std::filesystem::path>(pixels[0]));
}

namespace {
constexpr SlotDecl kStackInputs[] = {
    {"images", Arity::many, ArtifactType::image},
    {"mask", Arity::optional, ArtifactType::image},
};
constexpr OutputDecl kStackOutputs[] = {
    {"stack", "stack.rla", ArtifactType::stack},
    {"pixels", "pixels.rla", ArtifactType::pixel_list, true},
};
constexpr ParamDecl kStackParams[] = {
    {.name = "precision",
     .type = ParamType::choice,
     .default_json = R"("auto")",
     .choices = "auto|f32|f16",
     .user = true,
     .doc = "Storage of the stack: auto keeps 8-bit images as their codes with the table of "
            "their linear values (u8, the f32 values in a quarter of the bytes), anything else "
            "as f32."},
    {.name = "linearise",
     .type = ParamType::choice,
     .default_json = R"("auto")",
     .choices = "auto|gamma|none",
     .user = true,
     .doc = "How the images are linearised."},
    {.name = "gamma",
     .type = ParamType::number,
     .default_json = R"(2.2)",
     .lo = 0.01,
     .hi = 10.0,
     .doc = "Exponent of linearise gamma (capture.camera.gamma)."},
    kImageScaleParam,
};
}  // namespace

RELIGHT_STAGE_KIND(stack) = {"stack", 1, kStackInputs, kStackOutputs, kStackParams, run_stack};

namespace {

/// Tables of the codes of 8- and 16-bit images: read_image's float for each code
/// (io::code_values), as it is and through the gamma, with their half bits for f16 stacks.
/// Built once, read by every decoding thread.
struct CodeTables {
  std::vector<float> f32[2][2];          // [gamma applied][0: 8-bit, 1: 16-bit]
  std::vector<std::uint16_t> f16[2][2];  // the same as half bits
  CodeTables(double gamma, bool half) {
    for (int b = 0; b < 2; ++b)
      for (int g = 0; g < 2; ++g) {
        Image codes(b == 0 ? 256 : 65536, 1, 1);
        codes.data = io::code_values(b == 0 ? 8 : 16);
        if (g == 1) linearise_gamma(codes, gamma);
        f32[g][b] = std::move(codes.data);
        if (half) {
          f16[g][b].resize(f32[g][b].size());
          io::halves_from_floats(f32[g][b].data(), f16[g][b].data(), f32[g][b].size());
        }
      }
  }
};

/// Writes the codes of `img` through the table straight into stack row `row` (3 S values).
template <typename T>
void codes_into_row(const io::CodedImage& img, const std::vector<T>& table,
                    const std::vector<std::uint32_t>& index, T* row) {
  const std::size_t p = static_cast<std::size_t>(img.width) * img.height;
  const std::size_t s = index.empty() ? p : index.size();
  const std::size_t ch = static_cast<std::size_t>(img.channels);
  for (int c = 0; c < 3; ++c) {
    const std::size_t at = static_cast<std::size_t>(img.rgb_index[static_cast<std::size_t>(c)]);
    T* out = row + c * s;
    if (img.bits == 8) {
      const std::uint8_t* in = img.u8.data() + at;
      if (index.empty())
        for (std::size_t q = 0; q < p; ++q) out[q] = table[in[q * ch]];
      else
        for (std::size_t j = 0; j < s; ++j) out[j] = table[in[index[j] * ch]];
    } else {
      const std::uint16_t* in = img.u16.data() + at;
      if (index.empty())
        for (std::size_t q = 0; q < p; ++q) out[q] = table[in[q * ch]];
      else
        for (std::size_t j = 0; j < s; ++j) out[j] = table[in[index[j] * ch]];
    }
  }
}

/// read_image's floats of a coded image, through the table (channels as read_image gives).
Image linear_from_codes(const io::CodedImage& img, const std::vector<float>& table) {
  Image out(img.width, img.height, img.channels);
  const std::size_t p = out.pixel_count();
  const std::size_t ch = static_cast<std::size_t>(img.channels);
  // Codes are stored as decoded (B, G, R order for colour); read_image's are R, G, B(, A).
  const std::size_t order[4] = {static_cast<std::size_t>(img.rgb_index[0]),
                                static_cast<std::size_t>(img.rgb_index[1]),
                                static_cast<std::size_t>(img.rgb_index[2]), 3};
  for (std::size_t q = 0; q < p; ++q)
    for (std::size_t c = 0; c < ch; ++c)
      out.data[q * ch + c] = table[img.code(q, static_cast<int>(ch == 1 ? 0 : order[c]))];
  return out;
}

}  // namespace

void run_stack(const StageIO& io) {
  ParamReader p(relight_stage_kind_stack, io.params);
  const std::string precision = p.choice("precision");
  const std::string linearise = p.choice("linearise");
  const double gamma = p.number("gamma");
  // Image scale: every image (after linearisation) and the mask reduced by the same box filter.
  const double scale = image_scale_param(p);
  p.finish();
  const auto& paths = io.input_list("images");
  if (paths.empty()) fail("stack: no images given");
  // The headers first: one size for all, and whether every image is 8-bit codes.
  std::vector<io::ImageInfo> infos(paths.size());
  for_each_index(paths.size(), 0,
                 [&](std::size_t i, int) { infos[i] = io::read_image_info(paths[i]); });
  const io::ImageInfo& first = infos.front();
  for (std::size_t i = 1; i < paths.size(); ++i)
    if (infos[i].width != first.width || infos[i].height != first.height)
      fail(
          "{}: image is {}x{}, but {} (the first light's) is {}x{}; all images of a light "
          "stage must have one size",
          paths[i].string(), infos[i].width, infos[i].height, paths.front().string(), first.width,
          first.height);
  const int width = math::scaled_extent(first.width, scale);
  const int height = math::scaled_extent(first.height, scale);
  std::vector<std::uint32_t> index;
  if (!io.input_list("mask").empty()) {
    const auto& mask_path = io.input("mask");
    const Image mask = object_mask_from_image(io::read_image(mask_path), first.width, first.height,
                                              mask_path.string());
    index = object_pixels(math::scale_area(mask, scale), mask_path.string());
  }
  auto integer_format = [](const std::string& f) {
    return f == "png" || f == "tga" || f == "jpeg" || f == "tiff";
  };
  auto gamma_of = [&](const io::ImageInfo& info) {
    return linearise == "gamma" || (linearise == "auto" && integer_format(info.format)) ? 1 : 0;
  };
  // u8 codes are exact (each code's value is its table entry, the f32 stack's value) when
  // every image is 8-bit, decoded alike and not rescaled.
  const bool codes = precision == "auto" && scale == 1.0 &&
                     std::all_of(infos.begin(), infos.end(), [&](const auto& f) {
                       return f.bits == 8 && gamma_of(f) == gamma_of(first);
                     });
  const io::DType dtype = codes                ? io::DType::u8
                          : precision == "f16" ? io::DType::f16
                                               : io::DType::f32;
  // The stack file is made at its size and mapped: each image is decoded by one of the
  // threads and its codes go (through the linearisation table, or as they are for u8)
  // straight into its rows.
  StackWriter stack(io.output("stack.rla"), static_cast<int>(paths.size()), width, height, dtype,
                    index);
  const CodeTables tables(gamma, dtype == io::DType::f16);
  std::vector<std::uint8_t> identity(256);
  if (codes) {
    std::iota(identity.begin(), identity.end(), std::uint8_t{0});
    const std::vector<float>& values = tables.f32[gamma_of(first)][0];
    std::copy(values.begin(), values.end(), stack.code_values());
  }
  StepProgress progress(io, paths.size(), "image");
  for_each_index(paths.size(), 0, [&](std::size_t i, int) {
    const int g = gamma_of(infos[i]);
    // 8/16-bit PNG, JPEG, TIFF: codes through the table (the same floats as read_image and
    // linearise_gamma give); other formats through read_image.
    const std::optional<io::CodedImage> coded = io::read_coded_image(paths[i]);
    if (codes) {
      if (!coded || coded->bits != 8)
        fail("{}: its header gives 8-bit samples, but it decodes to {}", paths[i].string(),
             coded ? fmt::format("{}-bit ones", coded->bits) : std::string("floats"));
      codes_into_row(*coded, identity, stack.pixel_index(), stack.u8_row(static_cast<int>(i)));
      progress.step();
      return;
    }
    void* row = dtype == io::DType::f32 ? static_cast<void*>(stack.f32_row(static_cast<int>(i)))
                                        : static_cast<void*>(stack.f16_row(static_cast<int>(i)));
    const int b = coded && coded->bits == 16 ? 1 : 0;
    if (coded && scale == 1.0) {
      if (dtype == io::DType::f32)
        codes_into_row(*coded, tables.f32[g][b], stack.pixel_index(), static_cast<float*>(row));
      else
        codes_into_row(*coded, tables.f16[g][b], stack.pixel_index(),
                       static_cast<std::uint16_t*>(row));
    } else {
      Image img = coded ? linear_from_codes(*coded, tables.f32[g][b]) : io::read_image(paths[i]);
      if (!coded && g == 1) linearise_gamma(img, gamma);
      img = math::scale_area(img, scale);
      for (float v : img.data)
        if (!std::isfinite(v))
          fail("{}: a linearised value is not finite ({})", paths[i].string(), v);
      pack_image_row(img, stack.pixel_index(), dtype, row);
    }
    progress.step();
  });
  stack.commit();
  if (!index.empty()) write_pixel_list(io.output("pixels.rla"), width, height, index);
}

}  // namespace relight::stages
