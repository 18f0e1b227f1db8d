#include "plan/hdr.h"

#include "base/error.h"
#include "plan/common.h"

namespace relight::plan {

using nlohmann::json;

json hdr_params(const manifest::PipelineManifest* pipeline,
                const manifest::CaptureManifest& capture, const std::vector<double>& exposures,
                double reference) {
  json p = pipeline != nullptr ? section(*pipeline, "hdr_merge") : json::object();
  if (pipeline != nullptr) {
    const json w = user_param(*pipeline, "hdr_merge", "weighting");
    if (w != "hat")
      fail("{}: hdr_merge.weighting '{}' is not supported by the {} pipeline; use hat",
           where(*pipeline, "hdr_merge"), w.get<std::string>(),
           manifest::pipeline_kind_name(pipeline->kind.value));
  }
  p["response"] = manifest::response_name(capture.camera.response.value);
  p["gamma"] = capture.camera.gamma.value;
  p["smoothness"] = capture.camera.smoothness.value;
  json ex = json::array();
  for (double e : exposures) ex.push_back(e / reference);
  p["exposures"] = ex;
  if (capture.invalid_pixels.color) {
    const auto& c = capture.invalid_pixels.color->value;
    p["invalid_colour"] = {c[0], c[1], c[2]};
  }
  if (exposures.size() == 1 && capture.camera.response.value == manifest::Response::calibrate)
    p["response"] = "linear";  // one picture cannot calibrate a curve: taken as linear HDR
  return p;
}

NodeHandle add_hdr_merge(NodeBuilder& b, const std::string& id, json params,
                         const std::vector<manifest::Bracket>& brackets,
                         const std::optional<std::filesystem::path>& valid_mask,
                         std::string loc) {
  std::vector<core::InputRef> files;
  for (const auto& br : brackets) files.push_back(core::source(br.image.value));
  std::vector<Slot> slots = {{"brackets", std::move(files)}};
  if (valid_mask) slots.push_back({"valid_mask", {core::source(*valid_mask)}});
  return b.add("hdr_merge", id, std::move(params), std::move(slots), std::move(loc));
}

}  // namespace relight::plan
