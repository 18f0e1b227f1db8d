// Decoding and checking of pipeline manifests. Stage params are checked against
// schemas/pipeline.schema.json itself (read at run time), so helpers adding a stage param edit
// one place; the rest is decoded by hand with the schema's bounds.
#include "manifest/pipeline.h"

#include <fmt/format.h>

#include "base/error.h"
#include "io/envmap.h"
#include "io/image_io.h"
#include "io/input_file.h"
#include "manifest/decode.h"
#include "manifest/overrides.h"

namespace relight::manifest {

using detail::field_index;
using detail::field_key;
using detail::Reader;
using detail::YType;
using detail::ytype;
namespace fs = std::filesystem;

const char* pipeline_kind_name(PipelineKind kind) {
  switch (kind) {
    case PipelineKind::light_stage:
      return "light_stage";
    case PipelineKind::office_room:
      return "office_room";
    case PipelineKind::free_form:
      return "free_form";
    case PipelineKind::simulated_office:
      return "simulated_office";
  }
  return "?";
}

const Loc& StageParams::where(const std::string& key) const {
  auto it = param_locs.find(key);
  return it == param_locs.end() ? loc : it->second;
}

const StageParams* PipelineManifest::stage(const std::string& name) const {
  for (const auto& s : stages)
    if (s.kind.value == name) return &s;
  return nullptr;
}

namespace {

// Bytes a working-resolution pixel costs while the env maps are resampled and the lights'
// cells found (the map and its resampled copy in float RGB, the cell index, luminance and
// its sorted copy): the estimate checked against the memory available before any allocation.
constexpr double kBytesPerWorkingPixel = 48;

std::optional<std::string> working_resolution_problem(long long w, long long h) {
  const auto pixels = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  if (pixels > io::kMaxImagePixels)
    return fmt::format(
        "expected at most {} pixels (e.g. [16384, 8192]), found [{}, {}] = {} "
        "pixels",
        io::kMaxImagePixels, w, h, pixels);
  const double need = static_cast<double>(pixels) * kBytesPerWorkingPixel;
  if (auto avail = io::available_memory_bytes(); avail && need > static_cast<double>(*avail))
    return fmt::format("[{}, {}] needs about {} of memory, more than the {} available", w, h,
                       io::bytes_text(need), io::bytes_text(static_cast<double>(*avail)));
  return std::nullopt;
}

bool has(const YAML::Node& map, const char* key) { return map.IsMap() && map[key].IsDefined(); }
YAML::Node at(const YAML::Node& map, const char* key) { return map[key]; }

class PipelineDecoder {
 public:
  PipelineDecoder(Reader& r, PipelineManifest& m, const nlohmann::json& schema)
      : r_(r), m_(m), schema_(schema) {}

  void decode(const YAML::Node& root) {
    if (!r_.mapping(root, "", "a pipeline manifest")) return;
    r_.keys(root, "", {"pipeline", "description", "stages", "render", "outputs"},
            {"pipeline", "stages", "render"});
    if (has(root, "pipeline")) {
      if (auto c = r_.choice(at(root, "pipeline"), "pipeline",
                             {"light_stage", "office_room", "free_form", "simulated_office"}))
        m_.kind = {static_cast<PipelineKind>(c->value), c->loc};
    }
    if (has(root, "description")) {
      if (auto s = r_.string(at(root, "description"), "description", false)) m_.description = *s;
    }
    if (has(root, "stages")) stages(at(root, "stages"));
    if (has(root, "render")) render(at(root, "render"));
    if (has(root, "outputs")) outputs(at(root, "outputs"));
  }

 private:
  void stages(const YAML::Node& n) {
    const auto& schema = schema_.at("properties").at("stages");
    if (!detail::check_against_schema(r_, n, schema, schema_, "stages", true)) return;
    for (auto it = n.begin(); it != n.end(); ++it) {
      StageParams s;
      s.kind = {it->first.Scalar(), r_.loc(it->first)};
      s.loc = r_.loc(it->second);
      if (it->second.IsMap()) {
        s.params = detail::json_from_yaml(it->second);
        for (auto jt = it->second.begin(); jt != it->second.end(); ++jt)
          s.param_locs[jt->first.Scalar()] = r_.loc(jt->second);
      }
      m_.stages.push_back(std::move(s));
    }
  }

  void render(const YAML::Node& n) {
    Render& out = m_.render;
    out.loc = r_.loc(n);
    if (!r_.mapping(n, "render", "env maps and frame settings")) return;
    r_.keys(n, "render",
            {"envmaps", "working_resolution", "rotations", "exposure_stops", "normalise",
             "image_scale"},
            {"envmaps"});
    if (has(n, "envmaps")) {
      const YAML::Node list = at(n, "envmaps");
      if (r_.sequence(list, "render.envmaps", "lat-long env map files")) {
        for (std::size_t i = 0; i < list.size(); ++i)
          if (auto p = r_.path(list[i], field_index("render.envmaps", i)))
            out.envmaps.push_back(*p);
      }
    }
    if (has(n, "working_resolution")) {
      const YAML::Node wr = at(n, "working_resolution");
      if (!wr.IsSequence() || wr.size() != 2) {
        r_.problem(wr, "render.working_resolution",
                   fmt::format("expected [W, H] in pixels, found {}",
                               wr.IsSequence() ? fmt::format("a list of {}", wr.size())
                                               : detail::describe(wr)));
      } else {
        // The stages' limits (voronoi, simulate: W <= 2^15, H <= 2^14), as the schema says.
        auto w = r_.integer(wr[0], "render.working_resolution[0] (W)", 2, 32768);
        auto h = r_.integer(wr[1], "render.working_resolution[1] (H)", 1, 16384);
        if (w && h) {
          if (w->value != 2 * h->value)
            r_.problem(wr, "render.working_resolution",
                       fmt::format("expected a lat-long size with W = 2 x H, found [{}, {}]",
                                   w->value, h->value));
          else if (auto why = working_resolution_problem(w->value, h->value))
            r_.problem(wr, "render.working_resolution", *why);
          else
            out.working_resolution = Located<std::array<int, 2>>{
                {static_cast<int>(w->value), static_cast<int>(h->value)}, r_.loc(wr)};
        }
      }
    }
    if (has(n, "rotations")) {
      const YAML::Node rot = at(n, "rotations");
      YType t = ytype(rot);
      if (t == YType::sequence) {
        if (r_.sequence(rot, "render.rotations", "angles in degrees")) {
          std::vector<double> angles;
          bool ok = true;
          for (std::size_t i = 0; i < rot.size(); ++i) {
            auto a =
                r_.number(rot[i], field_index("render.rotations", i) + " (degrees)", -360, 360);
            ok = ok && a.has_value();
            if (a) angles.push_back(a->value);
          }
          if (ok) out.rotations = {angles, r_.loc(rot)};
        }
      } else if (t == YType::integer || t == YType::number) {
        if (auto count = r_.integer(rot, "render.rotations", 1, 100000)) {
          std::vector<double> angles;
          for (long long k = 0; k < count->value; ++k)
            angles.push_back(360.0 * static_cast<double>(k) / static_cast<double>(count->value));
          out.rotations = {angles, count->loc};
        }
      } else {
        r_.problem(rot, "render.rotations",
                   fmt::format("expected a number of rotations (an integer in [1, 100000]) or a "
                               "list of angles in degrees, found {}",
                               detail::describe(rot)));
      }
    }
    if (has(n, "exposure_stops")) {
      if (auto s = r_.number(at(n, "exposure_stops"), "render.exposure_stops", -64, 64))
        out.exposure_stops = *s;
    }
    if (has(n, "normalise")) {
      if (auto c = r_.choice(at(n, "normalise"), "render.normalise", {"max_channel_sum", "none"}))
        out.normalise = {static_cast<Normalise>(c->value), c->loc};
    }
    if (has(n, "image_scale")) {
      if (auto s = r_.number(at(n, "image_scale"), "render.image_scale", 0, 1, true))
        out.image_scale = *s;
    }
  }

  void outputs(const YAML::Node& n) {
    Outputs& out = m_.outputs;
    out.loc = r_.loc(n);
    if (!r_.mapping(n, "outputs", "which files are written")) return;
    r_.keys(n, "outputs", {"exr", "png", "video", "contact_sheet"}, {});
    if (has(n, "exr")) {
      if (auto c = r_.choice(at(n, "exr"), "outputs.exr", {"half", "float"}))
        out.exr = {static_cast<ExrOutput>(c->value), c->loc};
    }
    if (has(n, "png")) {
      if (auto b = r_.boolean(at(n, "png"), "outputs.png")) out.png = *b;
    }
    if (has(n, "video")) {
      const YAML::Node v = at(n, "video");
      if (ytype(v) == YType::boolean) {
        auto b = r_.boolean(v, "outputs.video");
        out.video = {b->value ? VideoOutput::yes : VideoOutput::no, b->loc};
      } else if (ytype(v) == YType::string && v.Scalar() == "auto") {
        out.video = {VideoOutput::automatic, r_.loc(v)};
      } else {
        r_.problem(v, "outputs.video",
                   fmt::format("expected auto, true or false, found {}", detail::describe(v)));
      }
    }
    if (has(n, "contact_sheet")) {
      if (auto b = r_.boolean(at(n, "contact_sheet"), "outputs.contact_sheet"))
        out.contact_sheet = *b;
    }
  }

  Reader& r_;
  PipelineManifest& m_;
  const nlohmann::json& schema_;
};

// The key node of the last part of `key_path` when it names a mapping entry (so an unknown
// key added by --set is reported at the --set, not at an unknown place in the file).
std::optional<YAML::Node> key_node(const YAML::Node& root, const std::string& key_path) {
  // A chain of handles, never assigned: YAML::Node assignment rebinds the tree's nodes.
  std::vector<YAML::Node> chain{root};
  std::string rest = key_path;
  while (true) {
    auto dot = rest.find('.');
    std::string part = rest.substr(0, dot);
    const YAML::Node cur = chain.back();
    if (!cur.IsMap() && !cur.IsSequence()) return std::nullopt;
    if (cur.IsSequence()) {
      if (dot == std::string::npos || part.empty() ||
          part.find_first_not_of("0123456789") != std::string::npos)
        return std::nullopt;
      std::size_t index = std::stoul(part);
      if (index >= cur.size()) return std::nullopt;
      chain.push_back(cur[index]);
    } else {
      bool found = false;
      for (auto it = cur.begin(); it != cur.end() && !found; ++it) {
        if (!it->first.IsScalar() || it->first.Scalar() != part) continue;
        if (dot == std::string::npos) return YAML::Node(it->first);
        chain.push_back(it->second);
        found = true;
      }
      if (!found) return std::nullopt;
    }
    rest = rest.substr(dot + 1);
  }
}

void check_meaning(Reader& r, const PipelineManifest& m) {
  for (std::size_t i = 0; i < m.render.envmaps.size(); ++i) {
    const auto& p = m.render.envmaps[i];
    std::string f = field_index("render.envmaps", i);
    if (auto why = io::input_file_problem(p.value, "an env map image")) {
      r.problem(p.loc, f,
                *why == "no such file" ? fmt::format("file not found: {}", p.value.string())
                                       : fmt::format("{}: {}", p.value.string(), *why));
      continue;
    }
    try {
      io::ImageInfo info = io::read_image_info(p.value);
      if (info.width != 2 * info.height)
        r.problem(p.loc, f,
                  fmt::format("expected a lat-long env map with width = 2 x height, found {}x{}{}",
                              info.width, info.height,
                              io::envmap_size_hint(p.value, info.width, info.height)));
      else if (auto w = io::envmap_header_warning(p.value))
        r.problems().warn(p.loc, fmt::format("{}: {}", f, *w));
    } catch (const UserError& e) {
      r.problem(p.loc, f, fmt::format("expected a readable image, found: {}", e.what()));
    }
  }
}

}  // namespace

namespace detail {

/// Decodes and checks a pipeline from an already loaded YAML root (after overrides).
std::optional<PipelineManifest> check_pipeline_node(YAML::Node root, const fs::path& path,
                                                    Problems& problems,
                                                    const std::vector<std::string>& overrides) {
  PipelineManifest m;
  m.file = path;
  m.folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  Reader reader(path.string(), m.folder, problems);
  std::size_t before = problems.items.size();
  for (const auto& text : overrides) {
    try {
      auto [key, value] = split_override(text);
      if (!root.IsMap()) fail("--set {}: the manifest is not a mapping", text);
      YAML::Node node = apply_override(root, key, value);
      reader.mark_override(node, text);
      if (auto k = key_node(root, key)) reader.mark_override(*k, text);
    } catch (const UserError& e) {
      problems.add(Loc{path.string(), 0, 0}, e.what());
    }
  }
  nlohmann::json schema = load_schema("pipeline.schema.json");
  PipelineDecoder(reader, m, schema).decode(root);
  const std::size_t warnings_before = problems.warnings.size();
  check_meaning(reader, m);
  if (problems.items.size() != before) return std::nullopt;
  m.warnings.assign(problems.warnings.begin() + static_cast<std::ptrdiff_t>(warnings_before),
                    problems.warnings.end());
  return m;
}

}  // namespace detail

std::optional<PipelineManifest> check_pipeline(const fs::path& path, Problems& problems,
                                               const std::vector<std::string>& overrides) {
  auto root = detail::load_yaml_file(path, problems);
  if (!root) return std::nullopt;
  return detail::check_pipeline_node(*root, path, problems, overrides);
}

PipelineManifest load_pipeline(const fs::path& path, const std::vector<std::string>& overrides) {
  Problems problems;
  auto m = check_pipeline(path, problems, overrides);
  if (!m) {
    problems.sort();
    throw UserError(problems.str());
  }
  return *m;
}

}  // namespace relight::manifest
