#pragma once
/// The fitted-basis artifacts (written by fit_lambertian, fit_ptm, fit_hsh, fit_rbf; read by
/// relight_basis and the report):
///  - coefficients.rla: the coefficient planes, laid out exactly like a stack (stack.h) with
///    the J basis terms in place of the N images: [J, 3, H, W], or [J, 3, S] for a compacted
///    stack (the fitted stack's pixels.rla goes with it), in the stack's precision (f32 for a
///    u8 stack). Term j of channel c at pixel p is coefficient c_j of that pixel's reflectance
///    function for unit-intensity light (the lights' intensities divided out).
///  - basis.json: {"model": "hsh", "name": "hsh2", "order": 2, "terms": 9, "lambda": 1e-3,
///    "sigma_rad": (rbf), "centres": [[x,y,z],...] (rbf), "lights": N, "fit_relative_rmse":
///    the fit's residual over the samples it used} or, when the light set cannot determine the
///    model and the fit was asked to skip rather than fail, {"name": ..., "skipped": "why"}
///    (coefficients.rla is then a one-element placeholder array, never read).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "math/light_basis.h"

namespace relight::artifacts {

/// basis.json's description of `basis` (model, name, order, terms, sigma_rad, centres).
nlohmann::json basis_to_json(const math::LightBasis& basis);

/// The basis of a basis.json object; throws UserError naming `source` when the model is
/// unknown, the order is not 1 .. 3, or an rbf lacks a positive width or its centres.
math::LightBasis basis_from_json(const nlohmann::json& j, const std::string& source);

/// Reads a JSON file; throws UserError naming it when it is missing or not JSON.
nlohmann::json read_json_file(const std::filesystem::path& path);

}  // namespace relight::artifacts
