#include "plan/hdr.h"

#include <cctype>

#include "base/error.h"
#include "plan/common.h"

namespace relight::plan {

using nlohmann::json;

json hdr_params(const manifest::PipelineManifest* pipeline,
                const manifest::CaptureManifest& capture, const std::vector<double>& exposures,
                double reference, const manifest::Condition* condition) {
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
  if (capture.camera.response.value == manifest::Response::calibrate)
    p["solver"] = capture.camera.solver.value;
  if (capture.camera.white_balance.loc.known()) {  // camera RAW brackets only (validated)
    p["white_balance"] = capture.camera.white_balance.value;
    if (const auto& m = capture.camera.white_balance_multipliers)
      p["white_balance_multipliers"] = {(*m)[0], (*m)[1], (*m)[2]};
  }
  json ex = json::array();
  for (double e : exposures) ex.push_back(e / reference);
  p["exposures"] = ex;
  if (capture.invalid_pixels.color) {
    const auto& c = capture.invalid_pixels.color->value;
    p["invalid_colour"] = {c[0], c[1], c[2]};
  }
  if (condition != nullptr && exposures.size() > 1) {
    if (condition->align_mtb.value) p["align"] = "mtb";
    if (condition->deghost.value) p["deghost"] = true;
  }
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

namespace {

bool is_float_file(const core::InputRef& ref) {
  const auto* s = std::get_if<core::SourceRef>(&ref);
  if (s == nullptr) return false;
  std::string e = s->path.extension().string();
  for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e == ".exr" || e == ".hdr" || e == ".pfm";
}

const core::InputSlot* slot(const core::Node& n, const std::string& name) {
  for (const auto& s : n.inputs)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace

void share_camera_response(Plan& plan, const manifest::CaptureManifest& capture) {
  std::vector<std::size_t> calibrating;
  bool any_set = false;
  for (std::size_t i = 0; i < plan.graph.nodes().size(); ++i) {
    const core::Node& n = plan.graph.nodes()[i];
    if (n.kind != "hdr_merge" || n.params.value("response", "") != "calibrate") continue;
    calibrating.push_back(i);
    const core::InputSlot* br = slot(n, "brackets");
    any_set = any_set || (br != nullptr && br->refs.size() > 1);
  }
  if (calibrating.empty()) return;
  json sets = json::array(), exposures = json::array();
  std::vector<core::InputRef> refs;
  json rp = json::object();
  for (std::size_t i : calibrating) {
    const core::Node& n = plan.graph.nodes()[i];
    const core::InputSlot* br = slot(n, "brackets");
    if (br == nullptr || br->refs.size() < 2) continue;
    sets.push_back(br->refs.size());
    for (const auto& r : br->refs) refs.push_back(r);
    for (const auto& e : n.params["exposures"]) exposures.push_back(e);
    if (rp.empty())
      for (const char* k : {"smoothness", "samples", "seed", "darkness", "saturation",
                            "invalid_colour", "solver"})
        if (n.params.contains(k)) rp[k] = n.params[k];
  }
  rp["sets"] = sets;
  rp["exposures"] = exposures;
  core::Graph g;
  std::optional<core::InputRef> response;
  if (any_set) {
    NodeBuilder b(g);
    const NodeHandle h = b.add("response", "response/camera", rp, {{"brackets", std::move(refs)}},
                               capture.camera.response.loc.str());
    b.publish(h, "response", "hdr/response.json");
    response = h.out("response");
  }
  std::size_t next = 0;
  for (std::size_t i = 0; i < plan.graph.nodes().size(); ++i) {
    core::Node n = plan.graph.nodes()[i];
    if (next < calibrating.size() && calibrating[next] == i) {
      ++next;
      const core::InputSlot* br = slot(n, "brackets");
      const bool single_float = br != nullptr && br->refs.size() == 1 && is_float_file(br->refs[0]);
      if (!response || single_float) {
        n.params["response"] = "linear";
      } else {
        n.params["response"] = "table";
        n.inputs.push_back({"response", {*response}});
      }
      for (const char* k : {"smoothness", "samples", "seed", "solver"}) n.params.erase(k);
    }
    g.add(std::move(n));
  }
  for (const auto& p : plan.graph.publications()) g.publish(p.from.node, p.from.output, p.to);
  plan.graph = std::move(g);
  plan.decisions["camera.response"] = {
      {"value", response ? "response/camera" : "linear"},
      {"reason",
       response ? fmt::format("one response for the camera, solved from {} bracket sets of {} "
                              "hdr_merge nodes and read by all of them",
                              sets.size(), calibrating.size())
                : std::string("calibrate: no bracket set has two exposures, taken as linear")}};
}

}  // namespace relight::plan
