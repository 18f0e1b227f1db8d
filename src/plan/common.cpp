#include "plan/common.h"

#include <fmt/format.h>

#include <cctype>
#include <stdexcept>

#include "plan/builder.h"

namespace relight::plan {

using nlohmann::json;

json section(const manifest::PipelineManifest& pipeline, std::string_view kind) {
  const manifest::StageParams* sp = pipeline.stage(std::string(kind));
  if (!sp || !sp->params.is_object()) return json::object();
  const stages::StageKind& k = declared_kind(kind, "stages." + std::string(kind));
  json p = json::object();
  for (const auto& [key, value] : sp->params.items()) {
    const stages::ParamDecl* d = k.param(key);
    if (d != nullptr && !d->planner) p[key] = value;
  }
  return p;
}

json user_param(const manifest::PipelineManifest& pipeline, std::string_view kind,
                std::string_view key, const json& fallback) {
  const manifest::StageParams* sp = pipeline.stage(std::string(kind));
  if (sp && sp->params.is_object() && sp->params.contains(key)) return sp->params[std::string(key)];
  return fallback;
}

json user_param(const manifest::PipelineManifest& pipeline, std::string_view kind,
                std::string_view key) {
  const stages::StageKind& k = declared_kind(kind, "stages." + std::string(kind));
  const stages::ParamDecl* d = k.param(key);
  if (d == nullptr || d->default_json.empty())
    throw std::logic_error(
        fmt::format("planner bug: stage kind {} declares no default for param '{}'", kind, key));
  return user_param(pipeline, kind, key, json::parse(d->default_json));
}

std::string where(const manifest::PipelineManifest& pipeline, std::string_view kind) {
  const manifest::StageParams* sp = pipeline.stage(std::string(kind));
  return sp ? sp->loc.str() : pipeline.file.string();
}

std::string env_name(const std::filesystem::path& p, std::set<std::string>& used) {
  std::string base = p.stem().string();
  for (char& c : base)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  std::string name = base;
  for (int k = 2; used.count(name); ++k) name = fmt::format("{}_{}", base, k);
  used.insert(name);
  return name;
}

json rotations_deg(const manifest::PipelineManifest& pipeline) {
  json rotations = json::array();
  for (double a : pipeline.render.rotations.value) rotations.push_back(a);
  return rotations;
}

json working_resolution(const manifest::PipelineManifest& pipeline) {
  json v = json::object();
  if (pipeline.render.working_resolution) {
    v["width"] = pipeline.render.working_resolution->value[0];
    v["height"] = pipeline.render.working_resolution->value[1];
  }
  return v;
}

json render_params(const manifest::PipelineManifest& pipeline) {
  return {
      {"normalise",
       pipeline.render.normalise.value == manifest::Normalise::none ? "none" : "max_channel_sum"},
      {"exposure_stops", pipeline.render.exposure_stops.value}};
}

json relight_params(const manifest::PipelineManifest& pipeline) {
  json p = section(pipeline, "relight");
  const json render = render_params(pipeline);
  for (const auto& [k, v] : render.items()) p[k] = v;
  return p;
}

json frames_params(const manifest::PipelineManifest& pipeline) {
  json p = section(pipeline, "frames");
  p["exr"] = pipeline.outputs.exr.value == manifest::ExrOutput::half ? "half" : "float";
  p["png"] = pipeline.outputs.png.value;
  p["contact_sheet"] = pipeline.outputs.contact_sheet.value;
  p["video"] = pipeline.outputs.video.value == manifest::VideoOutput::yes  ? "yes"
               : pipeline.outputs.video.value == manifest::VideoOutput::no ? "no"
                                                                           : "auto";
  return p;
}

}  // namespace relight::plan
