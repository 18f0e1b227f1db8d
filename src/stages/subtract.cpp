#include "stages/subtract.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/params.h"

namespace relight::stages {

double SubtractResult::clamped_fraction() const {
  const double total = clamped_sum + kept_sum;
  return total > 0.0 ? clamped_sum / total : 0.0;
}

SubtractResult subtract_images(const Image& minuend, std::span<const Image* const> subtrahends) {
  for (std::size_t k = 0; k < subtrahends.size(); ++k) {
    const Image& s = *subtrahends[k];
    if (!s.same_size(minuend) || s.channels != minuend.channels)
      fail("subtract: subtrahend {} is {}x{} with {} channels; the minuend is {}x{} with {}", k,
           s.width, s.height, s.channels, minuend.width, minuend.height, minuend.channels);
  }
  SubtractResult r;
  r.difference = minuend;
  const std::size_t ch = static_cast<std::size_t>(minuend.channels);
  const std::size_t colour = ch == 4 ? 3 : ch;
  for (std::size_t p = 0; p < minuend.pixel_count(); ++p)
    for (std::size_t c = 0; c < colour; ++c) {
      const std::size_t i = p * ch + c;
      double v = minuend.data[i];
      for (const Image* s : subtrahends) v -= s->data[i];
      if (!std::isfinite(v)) fail("subtract: pixel {} channel {} is not finite", p, c);
      if (v < 0.0) {
        ++r.clamped_values;
        r.clamped_sum -= v;
        v = 0.0;
      }
      r.kept_sum += v;
      r.difference.data[i] = static_cast<float>(v);
    }
  return r;
}

void run_subtract(const StageIO& io) {
  ParamReader p("subtract", io.params);
  p.finish();
  const Image minuend = io::read_image(io.input("minuend"));
  std::vector<Image> subs;
  for (const auto& f : io.input_list("subtrahends")) subs.push_back(io::read_image(f));
  if (subs.empty()) fail("subtract: the 'subtrahends' input is empty; expected one or more images");
  std::vector<const Image*> ptrs;
  for (const auto& s : subs) ptrs.push_back(&s);
  const SubtractResult r = subtract_images(minuend, ptrs);
  io::write_image(io.output("difference.exr"), r.difference);
  const nlohmann::json table = {{"clamped_values", r.clamped_values},
                                {"clamped_fraction", r.clamped_fraction()}};
  write_file_atomic(io.output("subtract.json"), table.dump(2) + "\n");
}

namespace {
constexpr SlotDecl kSubtractInputs[] = {
    {"minuend", Arity::one, ArtifactType::image},
    {"subtrahends", Arity::many, ArtifactType::image},
};
constexpr OutputDecl kSubtractOutputs[] = {
    {"difference", "difference.exr", ArtifactType::image},
    {"report", "subtract.json", ArtifactType::table},
};
}  // namespace

RELIGHT_STAGE_KIND(subtract) = {"subtract", 1, kSubtractInputs, kSubtractOutputs, {}, run_subtract};

}  // namespace relight::stages
