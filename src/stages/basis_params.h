#pragma once
/// Parameter declarations of the fitted-basis stages: the `basis` stage (the model choice,
/// whose params are the keys of stages.basis) and the fit stages the planner feeds from it.
#include "stages/stage.h"

namespace relight::stages {

inline constexpr ParamDecl kBasisLambdaParam = {
    .name = "lambda",
    .type = ParamType::number,
    .default_json = "0.001",
    .lo = 0.0,
    .hi = 1.0,
    .doc =
        "Relative ridge of the least-squares fits: lambda times the mean squared column of "
        "the design matrix is added to its normal equations."};
inline constexpr ParamDecl kBasisOrderParam = {
    .name = "order",
    .type = ParamType::integer,
    .default_json = "2",
    .lo = 1,
    .hi = 3,
    .doc = "hsh: order n of the hemispherical harmonics, (n + 1)^2 terms."};
inline constexpr ParamDecl kBasisSigmaParam = {
    .name = "rbf_sigma_deg",
    .type = ParamType::number,
    .default_json = "0",
    .lo = 0.0,
    .hi = 180.0,
    .doc =
        "rbf: width of the angular Gaussians, degrees; 0 for the mean angle from a light to "
        "its nearest neighbour."};
inline constexpr ParamDecl kBasisDropDarkParam = {
    .name = "drop_dark",
    .type = ParamType::number,
    .default_json = "0.25",
    .lo = 0.0,
    .hi = 0.9,
    .doc = "lambertian: fraction of each pixel's darkest samples left out (shadows)."};
inline constexpr ParamDecl kBasisDropBrightParam = {
    .name = "drop_bright",
    .type = ParamType::number,
    .default_json = "0.1",
    .lo = 0.0,
    .hi = 0.9,
    .doc = "lambertian: fraction of each pixel's brightest samples left out (highlights)."};
inline constexpr ParamDecl kBasisSkipParam = {
    .name = "skip_degenerate",
    .type = ParamType::boolean,
    .default_json = "false",
    .doc = "When the lights cannot determine the basis, record why instead of failing (auto)."};

}  // namespace relight::stages
