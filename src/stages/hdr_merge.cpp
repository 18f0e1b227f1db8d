#include "stages/hdr_merge.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "io/raw.h"
#include "math/deghost.h"
#include "math/mtb.h"
#include "math/response_calibrate.h"
#include "stages/hdr_merge_params.h"
#include "stages/params.h"
#include "stages/progress.h"

namespace relight::stages {

std::optional<std::array<float, 3>> read_invalid_colour(ParamReader& p, const char* kind) {
  const nlohmann::json& invalid = p.raw("invalid_colour");
  if (invalid.is_null()) return std::nullopt;
  if (!invalid.is_array() || invalid.size() != 3 || !invalid[0].is_number() ||
      !invalid[1].is_number() || !invalid[2].is_number())
    fail("{}: 'invalid_colour' must be [r, g, b] 8-bit codes, found {}", kind, invalid.dump());
  return std::array<float, 3>{invalid[0].get<float>() / 255.0f, invalid[1].get<float>() / 255.0f,
                              invalid[2].get<float>() / 255.0f};
}

math::CameraResponse response_from_json(const nlohmann::json& j, const std::string& what) {
  math::CameraResponse r;
  r.curve = math::ResponseCurve::table;
  const nlohmann::json* curve = j.is_object() && j.contains("curve") ? &j["curve"] : nullptr;
  if (curve == nullptr || !curve->is_array() || curve->size() != 3)
    fail("{}: expected a response with 'curve': 3 lists of 256 log exposures", what);
  for (std::size_t c = 0; c < 3; ++c) {
    const nlohmann::json& t = (*curve)[c];
    if (!t.is_array() || t.size() != 256)
      fail("{}: curve {} must list 256 log exposures", what, c);
    for (const auto& v : t) {
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        fail("{}: curve {} holds a value that is not a finite number", what, c);
      r.log_table[c].push_back(v.get<double>());
    }
    for (std::size_t z = 1; z < 256; ++z)
      if (r.log_table[c][z] < r.log_table[c][z - 1])
        fail("{}: curve {} falls at code {}; a response never decreases", what, c, z);
  }
  return r;
}

namespace {
constexpr SlotDecl kHdrMergeInputs[] = {
    {"brackets", Arity::many, ArtifactType::image},
    {"valid_mask", Arity::optional, ArtifactType::image},
    {"response", Arity::optional, ArtifactType::table},
};
constexpr OutputDecl kHdrMergeOutputs[] = {
    {"radiance", "radiance.exr", ArtifactType::image},
    {"confidence", "confidence.exr", ArtifactType::image},
    {"flags", "flags.exr", ArtifactType::image},
    {"report", "hdr_merge.json", ArtifactType::table},
};
constexpr ParamDecl kHdrMergeParams[] = {
    {.name = "exposures",
     .type = ParamType::array,
     .doc = "Exposure of each bracket relative to the reference (planner)."},
    {.name = "response",
     .type = ParamType::choice,
     .default_json = R"("srgb")",
     .choices = "linear|gamma|srgb|calibrate|table",
     .doc = "Camera response curve (capture.camera.response); table: the response input (the "
            "capture's one calibrated response); calibrate: solved from this node's brackets."},
    {.name = "gamma",
     .type = ParamType::number,
     .default_json = R"(2.2)",
     .lo = 0.1,
     .hi = 10.0,
     .doc = "Exponent of the gamma response."},
    kHdrSmoothnessParam,
    kHdrSamplesParam,
    kHdrSeedParam,
    kHdrSolverParam,
    kHdrDarknessParam,
    kHdrSaturationParam,
    {.name = "weighting",
     .type = ParamType::choice,
     .default_json = R"("hat")",
     .choices = "hat|uniform|gaussian",
     .user = true,
     .doc = "Weight of a code value in the merge: hat (0 at the dark and saturation levels, 1 "
            "midway), the one the merge computes (the planner refuses the others).",
     .planner = true},
    {.name = "domain",
     .type = ParamType::choice,
     .default_json = R"("linear")",
     .choices = "log|linear",
     .user = true,
     .doc = "linear: the mean of radiances weighted by hat x t^2 (maximum likelihood for noise "
            "constant in linear units, as Robertson's); log: eq. 2.1, the mean of log radiances "
            "weighted by hat x noise factor."},
    kHdrInvalidColourParam,
    {.name = "align",
     .type = ParamType::choice,
     .default_json = R"("none")",
     .choices = "none|mtb",
     .doc = "Bracket alignment (condition align): mtb = median-threshold-bitmap translation."},
    {.name = "deghost",
     .type = ParamType::boolean,
     .default_json = "false",
     .doc = "Ghost removal (condition deghost): moving content from the reference exposure."},
    {.name = "white_balance",
     .type = ParamType::choice,
     .default_json = R"("as_shot")",
     .choices = "as_shot|daylight|none|custom",
     .doc = "White balance of camera RAW brackets (camera.white_balance): the file's as-shot or "
            "daylight multipliers, none (unit), or custom (white_balance_multipliers)."},
    {.name = "white_balance_multipliers",
     .type = ParamType::array,
     .doc = "R, G, B multipliers of white_balance custom (positive; only ratios count)."},
    {.name = "deghost_threshold",
     .type = ParamType::number,
     .default_json = "0.5",
     .lo = 0.01,
     .hi = 10.0,
     .doc = "Disagreement with the reference exposure, in stops, that marks a ghost."},
};

// The response the merge uses: an analytic curve, the response input, or a calibration of this
// node's own brackets; `table` gets what to record about it.
math::CameraResponse merge_response(const StageIO& io, const std::string& response, double gamma,
                                    std::span<const HdrBracket> brackets,
                                    const HdrMergeOptions& options,
                                    const math::CalibrateOptions& cal, nlohmann::json& table) {
  math::CameraResponse r;
  r.gamma = gamma;
  if (response == "table") {
    if (io.input_list("response").empty())
      fail("hdr_merge: response 'table' needs the 'response' input (a response stage's output)");
    const nlohmann::json j = nlohmann::json::parse(read_file_text(io.input("response")));
    r = response_from_json(j, io.input("response").string());
    table["calibration"] = {{"solver", j.value("solver", "")},
                            {"degree", j.value("degree", 0)},
                            {"reason", j.value("reason", "")},
                            {"node", "the capture's response node (one curve per camera)"}};
    return r;
  }
  if (response == "calibrate") {
    math::BracketSet set;
    for (const auto& b : brackets) {
      set.images.push_back(b.image);
      set.exposures.push_back(b.exposure);
    }
    set.valid_mask = options.valid_mask;
    const math::Calibration c = math::calibrate_camera_response({&set, 1}, cal);
    table["calibration"] = {{"solver", c.solver}, {"degree", c.degree}, {"reason", c.reason}};
    table["curve"] = {c.response.log_table[0], c.response.log_table[1], c.response.log_table[2]};
    return c.response;
  }
  r.curve = response == "linear"  ? math::ResponseCurve::linear
            : response == "gamma" ? math::ResponseCurve::gamma
                                  : math::ResponseCurve::srgb;
  return r;
}

// Shifts of every bracket to the reference exposure (MTB), recorded in `table`.
std::vector<std::array<int, 2>> align_brackets(std::span<const HdrBracket> brackets,
                                               std::span<const double> exposures, int reference,
                                               nlohmann::json& table) {
  std::vector<std::array<int, 2>> shifts(brackets.size(), {0, 0});
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k = 0; k < brackets.size(); ++k) {
    if (static_cast<int>(k) != reference)
      shifts[k] = math::mtb_shift(*brackets[static_cast<std::size_t>(reference)].image,
                                  *brackets[k].image);
    list.push_back({{"bracket", k}, {"exposure", exposures[k]}, {"dx", shifts[k][0]},
                    {"dy", shifts[k][1]}});
  }
  table["alignment"] = {{"method", "mtb"}, {"reference", reference}, {"shifts", list}};
  return shifts;
}

// The white balance params as RAW read options (custom: positive R, G, B multipliers).
io::RawOptions raw_options(ParamReader& p) {
  io::RawOptions o;
  const std::string wb = p.choice("white_balance");
  const nlohmann::json& m = p.raw("white_balance_multipliers");
  if (wb == "custom") {
    if (!m.is_array() || m.size() != 3 || !m[0].is_number() || !m[1].is_number() ||
        !m[2].is_number())
      fail("hdr_merge: white_balance custom needs 'white_balance_multipliers': [r, g, b], found {}",
           m.dump());
    o.white_balance = std::array<double, 3>{m[0].get<double>(), m[1].get<double>(),
                                            m[2].get<double>()};
    for (double v : *o.white_balance)
      if (!(v > 0.0) || !std::isfinite(v))
        fail("hdr_merge: white_balance_multipliers must be positive, found {}", m.dump());
  } else if (!m.is_null()) {
    fail("hdr_merge: 'white_balance_multipliers' needs white_balance custom, found {}", wb);
  }
  if (wb == "none") o.white_balance = std::array<double, 3>{1.0, 1.0, 1.0};
  o.daylight = wb == "daylight";
  return o;
}

}  // namespace

RELIGHT_STAGE_KIND(hdr_merge) = {
    "hdr_merge", 2, kHdrMergeInputs, kHdrMergeOutputs, kHdrMergeParams, run_hdr_merge};

void run_hdr_merge(const StageIO& io) {
  ParamReader p(relight_stage_kind_hdr_merge, io.params);
  const nlohmann::json& exposures_json = p.raw("exposures");
  const auto& files = io.input_list("brackets");
  if (!exposures_json.is_array() || exposures_json.size() != files.size())
    fail(
        "hdr_merge: 'exposures' must list one relative exposure per bracket ({} brackets), "
        "found {}",
        files.size(), exposures_json.dump());
  HdrMergeOptions options;
  const std::string response = p.choice("response");
  const double gamma = p.number("gamma");
  math::CalibrateOptions cal;
  cal.lambda = p.number("smoothness");
  const int samples = p.integer("samples");
  cal.seed = static_cast<std::uint64_t>(p.integer("seed"));
  cal.solver = p.choice("solver");
  options.low = cal.low = p.number("darkness");
  options.high = cal.high = p.number("saturation");
  options.domain = p.choice("domain") == "log" ? HdrDomain::log : HdrDomain::linear;
  options.noise_power = options.domain == HdrDomain::log ? 2.0 : 0.0;
  options.exposure_power = options.domain == HdrDomain::log ? 0.0 : 2.0;
  options.invalid_colour = cal.invalid_colour = read_invalid_colour(p, "hdr_merge");
  const bool align = p.choice("align") == "mtb";
  const bool deghost = p.boolean("deghost");
  const double threshold = p.number("deghost_threshold");
  const std::string white_balance = p.choice("white_balance");
  const io::RawOptions raw = raw_options(p);
  p.finish();
  cal.per_bin = std::max(1, samples / (3 * 32 * static_cast<int>(std::max<std::size_t>(files.size(), 1))));
  std::vector<Image> images;
  images.reserve(files.size());
  StepProgress progress(io, files.size(), "bracket", 0.0, 0.5);  // decoding: half the work
  nlohmann::json table;
  nlohmann::json wb_used = nlohmann::json::array();
  for (const auto& f : files) {
    if (io::is_raw_file(f)) {  // camera RAW: linear, white-balanced as the manifest says
      const io::RawMetadata meta = io::read_raw_metadata(f);
      const std::array<double, 3> m = io::raw_white_balance(meta, raw, f.string());
      images.push_back(io::read_raw(f, raw));
      wb_used.push_back({{"file", f.filename().string()}, {"multipliers", {m[0], m[1], m[2]}}});
    } else {
      images.push_back(io::read_image(f));
    }
    progress.step();
  }
  if (!wb_used.empty())
    table["white_balance"] = {
        {"setting", white_balance},
        {"from", white_balance == "as_shot"    ? "each RAW file's as-shot multipliers"
                 : white_balance == "daylight" ? "each RAW file's daylight (D65) multipliers"
                 : white_balance == "none"     ? "unit multipliers (the sensor's colours)"
                                               : "camera.white_balance of the manifest"},
        {"brackets", wb_used}};
  std::vector<HdrBracket> brackets;
  std::vector<double> exposures;
  for (std::size_t k = 0; k < images.size(); ++k) {
    if (!exposures_json[k].is_number())
      fail("hdr_merge: exposure {} must be a number, found {}", k, exposures_json[k].dump());
    exposures.push_back(exposures_json[k].get<double>());
    brackets.push_back({&images[k], exposures.back()});
  }
  Image mask;
  if (!io.input_list("valid_mask").empty()) {
    mask = io::read_image(io.input("valid_mask"));
    options.valid_mask = &mask;
  }
  options.response = merge_response(io, response, gamma, brackets, options, cal, table);
  const int reference = math::reference_bracket(exposures);
  if (align && brackets.size() > 1) {
    io.report(0.05, "aligning");
    options.shifts = align_brackets(brackets, exposures, reference, table);
  }
  math::GhostMap ghosts;
  if (deghost && brackets.size() > 1) {
    io.report(0.1, "finding ghosts");
    std::vector<const Image*> ims;
    for (const auto& im : images) ims.push_back(&im);
    math::GhostOptions go;
    go.threshold_stops = threshold;
    go.low = options.low;
    go.high = options.high;
    ghosts = math::detect_ghosts(ims, exposures, options.shifts, options.response, go);
    options.ghosts = &ghosts.bits;
  }
  io.report(0.2, "merging");
  const HdrMergeResult r = merge_hdr(brackets, options);
  io::write_image(io.output("radiance.exr"), r.radiance);
  io::write_image(io.output("confidence.exr"), r.confidence);
  io::write_image(io.output("flags.exr"), r.flags);
  if (deghost)
    table["deghost"] = {
        {"reference", reference},
        {"threshold_stops", threshold},
        {"ghosted_pixels", ghosts.ghosted_pixels},
        {"ghosted_fraction", r.radiance.pixel_count() > 0
                                 ? static_cast<double>(ghosts.ghosted_pixels) /
                                       static_cast<double>(r.radiance.pixel_count())
                                 : 0.0}};
  table["response"] = response;
  table["flags"] = r.summary();
  write_file_atomic(io.output("hdr_merge.json"), table.dump(2) + "\n");
}

}  // namespace relight::stages
