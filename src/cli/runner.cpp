#include "cli/runner.h"

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <exception>
#include <string>
#include <variant>

#include "base/error.h"
#include "cli/app.h"
#include "io/image_io.h"
#include "io/input_file.h"
#include "stages/stage.h"

namespace relight::cli {

void StageRunner::run(const core::Node& node, const core::NodeJob& job) {
  const stages::StageKind* kind = stages::find_stage_kind(node.kind);
  if (kind == nullptr) fail("unknown stage kind '{}'", node.kind);
  if (kind->version != node.version)
    fail("stage '{}' is version {} but the plan was made for version {}", node.kind, kind->version,
         node.version);
  stages::StageIO io;
  io.params = node.params;
  io.inputs = job.inputs;
  io.output_dir = job.output_dir;
  io.progress = job.progress;
  try {
    kind->run(io);
  } catch (const UserError& e) {
    throw UserError(without_cache_paths(node, job, e.what()));
  } catch (const std::exception& e) {
    // The one boundary where library exceptions (OpenCV, OpenEXR, NLopt...) become messages.
    fail("{}: {}", node.kind, without_cache_paths(node, job, e.what()));
  }
}

std::string without_cache_paths(const core::Node& node, const core::NodeJob& job,
                                std::string message) {
  auto replace_all = [&message](const std::string& from, const std::string& to) {
    if (from.empty()) return false;
    bool any = false;
    for (auto at = message.find(from); at != std::string::npos;
         at = message.find(from, at + to.size())) {
      message.replace(at, from.size(), to);
      any = true;
    }
    return any;
  };
  const std::string where = node.location.empty() ? "" : ", from " + node.location;
  bool mapped = false;
  // Inputs that are other nodes' outputs live in the cache: name the node and the output.
  for (const auto& slot : node.inputs) {
    auto it = job.inputs.find(slot.name);
    if (it == job.inputs.end()) continue;
    for (std::size_t i = 0; i < slot.refs.size() && i < it->second.size(); ++i) {
      const auto* ref = std::get_if<core::NodeOutputRef>(&slot.refs[i]);
      if (ref == nullptr) continue;
      mapped = replace_all(it->second[i].string(),
                           fmt::format("'{}' (output of node '{}')", ref->output, ref->node)) ||
               mapped;
    }
  }
  // What this node is writing lives in the cache's tmp/ folder: name the node's output.
  std::string out = job.output_dir.string();
  while (!out.empty() && out.back() == '/') out.pop_back();
  mapped = replace_all(out + "/", fmt::format("node '{}' output ", node.id)) || mapped;
  mapped = replace_all(out, fmt::format("node '{}' output", node.id)) || mapped;
  if (mapped && !where.empty()) message += fmt::format(" (node '{}'{})", node.id, where);
  return message;
}

namespace {

// Bytes per (rotation, light) of the relighting weights (3 doubles, and 3 floats per frame).
constexpr double kBytesPerRotationLight = 36;
// Bytes per pixel of each image held in the stack (float RGB).
constexpr double kBytesPerStackPixel = 12;

// Refuses, before anything is allocated, a pipeline whose rotations x lights weights or whose
// image stack need more memory than is available, naming the field that asks for it.
void check_memory_estimate(const manifest::PipelineManifest& p,
                           const manifest::CaptureManifest& c) {
  auto avail = io::available_memory_bytes();
  if (!avail) return;
  std::vector<const manifest::Located<std::filesystem::path>*> images;
  if (c.light_stage)
    for (const auto& i : c.light_stage->images) images.push_back(&i);
  for (const auto& cond : c.conditions)
    for (const auto& b : cond.brackets) images.push_back(&b.image);
  if (images.empty()) return;
  const double lights =
      static_cast<double>(c.light_stage ? c.light_stage->images.size() : c.conditions.size());
  const double rotations = static_cast<double>(p.render.rotations.value.size());
  const double weights = rotations * lights * kBytesPerRotationLight;
  double stack = 0;
  try {
    io::ImageInfo info = io::read_image_info(images.front()->value);
    stack = static_cast<double>(images.size()) * info.width * info.height *
            p.render.image_scale.value * p.render.image_scale.value * kBytesPerStackPixel;
  } catch (const UserError&) {
    // an unreadable image is reported by the stage that reads it
  }
  const double have = static_cast<double>(*avail);
  if (weights + stack <= have) return;
  const bool rotations_dominate = weights >= stack;
  const manifest::Loc& where = rotations_dominate ? p.render.rotations.loc : images.front()->loc;
  fail(
      "{}: {}: the run needs about {} of memory ({} for {} rotations x {} lights, {} for the "
      "stack of {} images), more than the {} available",
      where.str(), rotations_dominate ? "render.rotations" : "images",
      io::bytes_text(weights + stack), io::bytes_text(weights), rotations, lights,
      io::bytes_text(stack), images.size(), io::bytes_text(have));
}

}  // namespace

LoadedPipeline load_and_plan(const std::filesystem::path& pipeline,
                             const std::filesystem::path& capture,
                             const std::vector<std::string>& overrides) {
  manifest::PipelineManifest p = manifest::load_pipeline(pipeline, overrides);
  for (const auto& w : p.warnings) spdlog::warn("{}", w.str());
  manifest::CaptureManifest c = manifest::load_capture(capture);
  for (const auto& w : c.warnings) spdlog::warn("{}", w.str());
  check_memory_estimate(p, c);
  plan::Plan plan = plan::plan_pipeline(p, c);
  return {std::move(p), std::move(c), std::move(plan)};
}

std::filesystem::path default_cache_dir() {
  const char* env = std::getenv("RELIGHT_CACHE");
  if (env != nullptr && *env != '\0') return env;
  return ".relight-cache";
}

std::filesystem::path default_out_dir(const manifest::CaptureManifest& capture) {
  return std::filesystem::path("out") / capture.name.value;
}

void add_executor_verbs(CLI::App& app, int& exit_code) {
  if (!plan::have_pipeline_planners()) return;
  add_run_verb(app, exit_code);
  add_status_verb(app, exit_code);
  add_dag_verb(app, exit_code);
  add_clean_verb(app, exit_code);
}

}  // namespace relight::cli
