#pragma once
// Shared by the planner graph-shape tests (tests/unit/plan/<pipeline>_test.cpp): small
// synthetic captures written by synth, pipelines written as text, and what a test asks of a
// planned graph (nodes by kind, the refs of a slot, and which nodes a param change reruns).
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "core/executor.h"
#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/plan.h"
#include "synth/captures.h"
#include "synth/scene.h"

namespace plan_test {

namespace fs = std::filesystem;
using namespace relight;

inline fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("relight_plan_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

inline void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

/// A synthetic capture of `kind` (`size` pixels square) in DIR/capture; returns its manifest.
inline fs::path synth_capture(const fs::path& dir, synth::CaptureKind kind, int size,
                              const synth::CaptureOptions& options) {
  synth::Scene scene = synth::default_scene();
  scene.width = scene.height = size;
  return synth::write_capture(kind, scene, options, dir / "capture").manifest;
}

/// Two small HDR env maps DIR/a.hdr and DIR/b.hdr.
inline void write_envmaps(const fs::path& dir) {
  cv::imwrite((dir / "a.hdr").string(), cv::Mat(8, 16, CV_32FC3, cv::Scalar(1, 0.5, 0.25)));
  cv::imwrite((dir / "b.hdr").string(), cv::Mat(8, 16, CV_32FC3, cv::Scalar(0.2, 0.4, 0.8)));
}

/// Plans DIR/pipeline.yaml (text `yaml`) on `capture` with `overrides` (--set).
inline plan::Plan plan_of(const fs::path& dir, const std::string& yaml, const fs::path& capture,
                          const std::vector<std::string>& overrides = {}) {
  write_text(dir / "pipeline.yaml", yaml);
  const auto pipeline = manifest::load_pipeline(dir / "pipeline.yaml", overrides);
  return plan::plan_pipeline(pipeline, manifest::load_capture(capture));
}

/// Node ids of kind `kind`, in graph order.
inline std::vector<std::string> ids_of_kind(const plan::Plan& p, const std::string& kind) {
  std::vector<std::string> ids;
  for (const auto& n : p.graph.nodes())
    if (n.kind == kind) ids.push_back(n.id);
  return ids;
}

/// Node count per kind.
inline std::map<std::string, int> kind_counts(const plan::Plan& p) {
  std::map<std::string, int> m;
  for (const auto& n : p.graph.nodes()) ++m[n.kind];
  return m;
}

/// The node `id` (REQUIREd to exist).
inline const core::Node& node(const plan::Plan& p, const std::string& id) {
  const core::Node* n = p.graph.find(id);
  INFO("node " << id);
  REQUIRE(n != nullptr);
  return *n;
}

/// The nodes slot `slot` of node `id` reads from, one entry per ref ("" for a source file).
inline std::vector<std::string> feeders(const plan::Plan& p, const std::string& id,
                                        const std::string& slot) {
  std::vector<std::string> from;
  for (const auto& s : node(p, id).inputs)
    if (s.name == slot)
      for (const auto& r : s.refs)
        from.push_back(std::holds_alternative<core::NodeOutputRef>(r)
                           ? std::get<core::NodeOutputRef>(r).node
                           : std::string());
  return from;
}

/// Whether node `id` has slot `slot`.
inline bool has_slot(const plan::Plan& p, const std::string& id, const std::string& slot) {
  for (const auto& s : node(p, id).inputs)
    if (s.name == slot) return true;
  return false;
}

/// The node ids a change from plan `a` to plan `b` reruns: nodes whose declaration (kind,
/// version, params, outputs, input refs) differs or that are new, and every node downstream
/// of one (its input's content may change). Both plans must be of the same capture.
inline std::set<std::string> rerun(const plan::Plan& a, const plan::Plan& b) {
  std::set<std::string> changed;
  for (std::size_t i : b.graph.topological_order()) {
    const core::Node& n = b.graph.nodes()[i];
    const core::Node* old = a.graph.find(n.id);
    bool dirty = old == nullptr || core::node_declaration(*old) != core::node_declaration(n);
    for (std::size_t d : b.graph.dependencies(i))
      dirty = dirty || changed.count(b.graph.nodes()[d].id);
    if (dirty) changed.insert(n.id);
  }
  return changed;
}

/// The kinds of the nodes in `ids`.
inline std::set<std::string> kinds_of(const plan::Plan& p, const std::set<std::string>& ids) {
  std::set<std::string> kinds;
  for (const auto& id : ids) kinds.insert(node(p, id).kind);
  return kinds;
}

}  // namespace plan_test
