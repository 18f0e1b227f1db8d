#pragma once
/// The params hdr_merge and response share (each kind lists them in its own table), and the
/// reading of the invalid-pixel colour.
#include <array>
#include <optional>

#include "stages/params.h"
#include "stages/stage.h"

namespace relight::stages {

inline constexpr ParamDecl kHdrSmoothnessParam = {
    .name = "smoothness",
    .type = ParamType::number,
    .default_json = R"(50)",
    .lo = 0.0,
    .hi = 1000000.0,
    .doc = "Debevec-Malik smoothness lambda (camera.smoothness)."};
inline constexpr ParamDecl kHdrSamplesParam = {
    .name = "samples",
    .type = ParamType::integer,
    .default_json = R"(3000)",
    .lo = 2,
    .hi = 100000,
    .user = true,
    .doc = "Target number of calibration points, stratified over channel, exposure and code."};
inline constexpr ParamDecl kHdrSeedParam = {.name = "seed",
                                            .type = ParamType::integer,
                                            .default_json = R"(1)",
                                            .lo = 0,
                                            .hi = 2147483647,
                                            .doc = "Seed of the calibration's point sampling."};
inline constexpr ParamDecl kHdrDarknessParam = {
    .name = "darkness",
    .type = ParamType::number,
    .default_json = R"(0.00196078431372549)",
    .lo = 0.0,
    .hi = 1.0,
    .hi_open = true,
    .user = true,
    .doc = "Code value [0..1) at or below which a pixel counts as too dark (weight 0). Default "
           "0.5/255."};
inline constexpr ParamDecl kHdrSaturationParam = {
    .name = "saturation",
    .type = ParamType::number,
    .default_json = R"(0.9980392156862745)",
    .lo = 0.0,
    .hi = 1.0,
    .lo_open = true,
    .user = true,
    .doc = "Code value (0..1] at or above which a pixel counts as saturated (weight 0). Default "
           "254.5/255."};
inline constexpr ParamDecl kHdrInvalidColourParam = {
    .name = "invalid_colour",
    .type = ParamType::array,
    .doc = "RGB code value of pixels the camera marks invalid (capture.invalid_pixels.color)."};
inline constexpr ParamDecl kHdrSolverParam = {
    .name = "solver",
    .type = ParamType::choice,
    .default_json = R"("auto")",
    .choices = "auto|debevec_malik|robertson|mitsunaga_nayar",
    .doc = "Response solver (camera.solver): auto picks the best held-out fit."};

/// The invalid_colour param as stored values in [0, 1], or nullopt when not given.
std::optional<std::array<float, 3>> read_invalid_colour(ParamReader& p, const char* kind);

}  // namespace relight::stages
