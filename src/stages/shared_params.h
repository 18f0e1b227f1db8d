#pragma once
/// Parameter declarations that several stage kinds share (each kind lists them in its own
/// params table): the image scale, the integration options of integrate and simulate, and the
/// frame normalisation of relight and truth.
#include "stages/stage.h"

namespace relight::stages {

inline constexpr ParamDecl kImageScaleParam = {
    .name = "image_scale",
    .type = ParamType::number,
    .default_json = "1",
    .lo = 0.0,
    .hi = 1.0,
    .lo_open = true,
    .doc = "Image scale of the stack and frames (render.image_scale)."};

inline constexpr ParamDecl kIntegrationKindParam = {
    .name = "kind",
    .type = ParamType::choice,
    .default_json = R"("point")",
    .choices = "point|gaussian_pixel|gaussian_angular",
    .doc = "Point weights, or a Gaussian in pixels or on the sphere."};
inline constexpr ParamDecl kIntegrationVarianceParam = {
    .name = "variance",
    .type = ParamType::number,
    .default_json = "300",
    .lo = 1e-6,
    .hi = 1e12,
    .doc = "gaussian_pixel: variance in working-resolution pixels^2."};
inline constexpr ParamDecl kIntegrationSigmaParam = {
    .name = "sigma_deg",
    .type = ParamType::number,
    .default_json = "5",
    .lo = 1e-3,
    .hi = 1e6,
    .doc = "gaussian_angular: angular standard deviation, degrees."};
inline constexpr ParamDecl kIntegrationIntensitiesParam = {
    .name = "intensities",
    .type = ParamType::choice,
    .default_json = R"("divide")",
    .choices = "divide|multiply|ignore",
    .doc = "Light stage: divide each image by its light's intensity, multiply or ignore."};

inline constexpr ParamDecl kNormaliseParam = {
    .name = "normalise",
    .type = ParamType::choice,
    .default_json = R"("max_channel_sum")",
    .choices = "max_channel_sum|none",
    .doc = "Divide each frame by its weights' largest per-channel sum (render.normalise)."};
inline constexpr ParamDecl kExposureStopsParam = {
    .name = "exposure_stops",
    .type = ParamType::number,
    .default_json = "0",
    .lo = -64.0,
    .hi = 64.0,
    .doc = "Exposure change of the frames, stops (render.exposure_stops)."};

}  // namespace relight::stages
