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

SubtractResult subtract_images(const Image& minuend, std::span<const Image* const> subtrahends,
                               bool clamp_negative) {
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
        if (clamp_negative) v = 0.0;
      } else {
        r.kept_sum += v;
      }
      r.difference.data[i] = static_cast<float>(v);
    }
  return r;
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
constexpr ParamDecl kSubtractParams[] = {
    {.name = "indirect",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .user = true,
     .doc = "Subtract the dark-room condition from every condition.",
     .planner = true},
    {.name = "overlaps",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .user = true,
     .doc = "Subtract each overlap_of half from its full condition.",
     .planner = true},
    {.name = "clamp_negative",
     .type = ParamType::boolean,
     .default_json = R"(false)",
     .user = true,
     .doc = "Clamp negative differences to 0 here (false, the default: they stay signed through "
            "the lighting basis and relighting, and only the output frames are clamped).",
     .planner = true},
};
}  // namespace

RELIGHT_STAGE_KIND(subtract) = {"subtract",      2,           kSubtractInputs, kSubtractOutputs,
                                kSubtractParams, run_subtract};

void run_subtract(const StageIO& io) {
  ParamReader p(relight_stage_kind_subtract, io.params);
  const bool clamp_negative = p.boolean("clamp_negative");
  p.finish();
  const Image minuend = io::read_image(io.input("minuend"));
  std::vector<Image> subs;
  for (const auto& f : io.input_list("subtrahends")) subs.push_back(io::read_image(f));
  if (subs.empty()) fail("subtract: the 'subtrahends' input is empty; expected one or more images");
  std::vector<const Image*> ptrs;
  for (const auto& s : subs) ptrs.push_back(&s);
  const SubtractResult r = subtract_images(minuend, ptrs, clamp_negative);
  io::write_image(io.output("difference.exr"), r.difference);
  const nlohmann::json table = {{"negative_values", r.clamped_values},
                                {"negative_fraction", r.clamped_fraction()},
                                {"clamped", clamp_negative}};
  write_file_atomic(io.output("subtract.json"), table.dump(2) + "\n");
}

}  // namespace relight::stages
