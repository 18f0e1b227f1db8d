#pragma once
/// The Blender Cycles reference scenes of `bench accuracy` (issue 14): rendering a scene
/// description with scripts/cycles/render.py into a cache folder (reused while the scene and
/// the scripts are unchanged), reading the truth it wrote (truth/cycles_truth.json), and the
/// error measures: relative RMSE inside the object mask, absolute and after the best global
/// scale, and the basis's own limit (the best non-negative combination of basis images).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "math/image.h"

namespace relight::bench::cycles {

/// Where the scripts and Blender are.
struct Renderer {
  std::filesystem::path scripts;  ///< scripts/cycles of the source tree
  std::string blender = "blender";
  std::filesystem::path cache;  ///< rendered scenes, one folder each
};

/// The folder holding scene `scene_file` rendered by Cycles: cache/<stem>-<key>, where the
/// key hashes the scene text and every script. Renders it (Blender as a child process, its
/// log in the folder) when missing. Throws UserError when Blender fails or is missing.
std::filesystem::path rendered_scene(const Renderer& r, const std::filesystem::path& scene_file);

/// One env map of the truth: its file and the object under it at each rotation.
struct EnvTruth {
  std::string name;            ///< the file's stem
  std::filesystem::path file;  ///< the original map Cycles lit the world with
  std::vector<Image> frames;   ///< per rotation, radiance (RGB)
};

/// truth/cycles_truth.json of a rendered scene with its frames and the object mask.
struct Truth {
  std::vector<EnvTruth> envs;
  std::vector<double> rotations_deg;
  double linear_scale = 1.0;  ///< relit frame = linear_scale x truth radiance
  double noise = 0.0;         ///< relative RMS noise of one truth frame
  int samples = 0;
  Image mask;  ///< the object (1 channel)
};
Truth read_truth(const std::filesystem::path& dir);

/// A method's error on one env map, pooled over its rotations' frames (f relit, t =
/// linear_scale x truth, inside the object mask, RGB).
struct Score {
  double absolute = 0.0;    ///< relative RMSE ||f - t|| / ||t||
  double scaled = 0.0;      ///< the same after the best global scale of f (one per env map)
  double brightness = 0.0;  ///< <f, t> / <t, t> over every frame: 1 is the right brightness
  double best_scale = 0.0;  ///< <f, t> / <f, f>: the global scale `scaled` applies to f
  double mean_ratio = 0.0;  ///< sum f / sum t over every frame and channel (exposure)
};
Score score(const std::vector<Image>& frames, const Truth& truth, std::size_t env);

/// The basis's limit: per frame, the best non-negative combination p of `basis` (same size as
/// the truth) fitted to the truth frame t inside the mask (NNLS per colour channel, as the
/// pipeline's weights are per image and channel), pooled over the env map's frames as Score
/// is: absolute = scaled = ||p - t|| / ||t||, brightness = <p, t> / <t, t> (= 1 - absolute^2,
/// as the fit is a projection: the best the basis can do is that much darker than the truth
/// by this measure).
Score basis_limit_score(const std::vector<Image>& basis, const Truth& truth, std::size_t env);
/// basis_limit_score(...).absolute.
double basis_limit(const std::vector<Image>& basis, const Truth& truth, std::size_t env);

}  // namespace relight::bench::cycles
