#pragma once
/// The simulated office room (thesis 6.2): a dense capture (a light stage: its stack and light
/// directions) relit under each lighting condition of an office room, i.e. under each
/// condition's lat-long probe, gives the object "as it would look in that room light", one
/// HDR image per condition: a simulated office capture of an object that was never in the room.
/// Relighting the simulated capture with the office method and comparing it with the light
/// stage's own relighting, frame by frame, measures the office method against the denser one
/// on the same object.
///
/// Each condition is the light-stage method with the probe as the env map: Voronoi cells of
/// the light directions on the probe, weights integrated over the cells (point or Gaussian,
/// the integrate stage's code), and one weighted sum of the stack, radiometric (no
/// normalisation): image = sum_i w_i X_i, w_i = integral of the probe over cell i / I_i. A
/// probe whose only light lies at light j's direction with radiance x solid angle I_j gives
/// image j exactly.
#include <string>
#include <vector>

#include "artifacts/cells.h"
#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "math/image.h"
#include "stages/integrate.h"
#include "stages/stage.h"

namespace relight::stages {

/// The linear RGB image of `stack` relit under the lat-long `probe` (linear radiance; 1, 3 or
/// 4 channels: grey is repeated, alpha dropped) with the light-stage method. `cells` (the
/// Voronoi cells of `lights` at the probe's size) is computed when null. Throws UserError when
/// the stack and the light set differ in count, or a pixel comes out non-finite.
Image simulate_under_probe(const artifacts::StackView& stack, const artifacts::LightSet& lights,
                           const Image& probe, const IntegrateOptions& options,
                           const artifacts::CellMap* cells = nullptr);

/// The output name of condition k's simulated image: "sim_0003.exr".
std::string simulated_image_name(int k);

/// Stage `simulate`. Inputs: "stack" (stack.rla of the dense capture, linear; "pixels" with
/// a compacted stack, whose images are then 0 outside the object), "lights"
/// (directions.json), "probes" (one lat-long probe per office condition, linear radiance, in
/// condition order). Params: kind (point | gaussian_pixel | gaussian_angular, default point),
/// sigma_deg, variance, intensities (divide | multiply | ignore) as for integrate; width and
/// height (the probes are resampled to this size, energy preserving; default their own);
/// conditions (the condition ids, for simulate.json; default c0, c1...). Outputs:
/// simulated_image_name(k) for every probe (float EXR, the stack's linear units) and
/// simulate.json (per condition: id, probe energy per channel, weight sums, image mean).
void run_simulate(const StageIO& io);

}  // namespace relight::stages
