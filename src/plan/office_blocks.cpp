#include "plan/office_blocks.h"

#include <cctype>
#include <filesystem>

#include "plan/common.h"
#include "plan/hdr.h"

namespace relight::plan {

namespace {

bool is_float_image(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e == ".exr" || e == ".hdr" || e == ".pfm";
}

}  // namespace

core::InputRef add_probe(NodeBuilder& b, const std::string& prefix,
                         const manifest::PipelineManifest& pipeline, bool hdr_section,
                         const manifest::CaptureManifest& capture, const manifest::Condition& c,
                         const std::vector<double>& exposures, double reference) {
  const manifest::Probe& pr = *c.probe;
  const std::string id = c.id.value;
  core::InputRef merged = core::source(pr.brackets.front().image.value);
  const bool single_hdr = pr.brackets.size() == 1 && is_float_image(pr.brackets[0].image.value);
  if (!single_hdr || pr.brackets.front().shutter || pr.brackets.front().stops) {
    const NodeHandle h = add_hdr_merge(
        b, prefix + "hdr_probe/" + id,
        hdr_params(hdr_section ? &pipeline : nullptr, capture, exposures, reference, &c),
        pr.brackets,
        std::nullopt, pr.loc.str());
    merged = h.out("radiance");
  }
  if (pr.format.value == manifest::ProbeFormat::mirror_ball) {
    nlohmann::json up = section(pipeline, "probe_unwrap");
    if (pr.circle)  // else probe_unwrap finds the ball
      up["circle"] = {pr.circle->value.cx, pr.circle->value.cy, pr.circle->value.r};
    if (const auto fov = manifest::camera_fov_deg(capture.camera)) up["fov_deg"] = *fov;
    const NodeHandle u =
        b.add("probe_unwrap", prefix + "probe/" + id, up, {{"ball", {merged}}}, pr.loc.str());
    merged = u.out("latlong");
  }
  return merged;
}

void add_subtraction(NodeBuilder& b, const std::string& prefix,
                     const manifest::PipelineManifest& pipeline, const manifest::Condition* dark,
                     std::vector<ConditionImages>& conds) {
  const bool indirect = user_param(pipeline, "subtract", "indirect", true).get<bool>();
  const bool overlaps = user_param(pipeline, "subtract", "overlaps", true).get<bool>();
  const nlohmann::json params = section(pipeline, "subtract");
  const std::vector<ConditionImages> before = conds;  // the subtrahends
  auto find = [&](const std::string& cid) -> const ConditionImages* {
    for (const ConditionImages& p : before)
      if (p.c->id.value == cid) return &p;
    return nullptr;
  };
  for (ConditionImages& pc : conds) {
    const ConditionImages* minus = nullptr;
    if (overlaps && pc.c->overlap_of)
      minus = find(pc.c->overlap_of->value);  // dark cancels
    else if (indirect && dark != nullptr && pc.c != dark)
      minus = find(dark->id.value);
    if (minus == nullptr) continue;
    const std::string id = prefix + "sub/" + pc.c->id.value;
    const NodeHandle o =
        b.add("subtract", id + "/object", params,
              {{"minuend", {pc.object}}, {"subtrahends", {minus->object}}}, pc.c->loc.str());
    pc.object = o.out("difference");
    if (pc.probe && minus->probe) {
      const NodeHandle p =
          b.add("subtract", id + "/probe", params,
                {{"minuend", {*pc.probe}}, {"subtrahends", {*minus->probe}}}, pc.c->loc.str());
      pc.probe = p.out("difference");
    }
  }
}

}  // namespace relight::plan
