# yaml-language-server: $schema=../schemas/pipeline.schema.json
# The simulated office room (thesis 6.2): a light-stage capture (the dense one, --capture) is
# relit under each lighting condition of an office room (the probes of the office capture named
# by stages.simulate.office) to make a simulated office capture of the same object; the office
# method relights that, and metrics.json compares its frames with the light stage's own
# relighting, frame by frame, inside the object mask.
#   relight-pipeline synth --kind light_stage --lights 64 --size 64x48 --out /tmp/ls
#   relight-pipeline synth --kind office_room --size 64x48 --probe-width 64 --ball-size 64 --out /tmp/office
#   relight-pipeline run pipelines/simulated_office.yaml --capture /tmp/ls/capture.yaml \
#     --set stages.simulate.office=/tmp/office/capture.yaml --out /tmp/sim
# Outputs: metrics.json (office vs dense), dense/frames/<env>, office/frames/<env>,
# simulated/<condition>.exr, and for synthetic captures dense/metrics.json and
# office/metrics.json (each against ground truth). Relative paths here are from this folder.
# Frames are radiometric (normalise: none) so the two methods are compared in the same units;
# the office weights are the projection of the env map on the conditions' probes (optimise
# basis: probes), stable where the masks basis is not (--set stages.optimise.basis=masks).
pipeline: simulated_office
description: Light-stage relighting vs the office method on a simulated office capture of the same object.
stages:
  simulate: {office: ../captures/sample/capture.yaml}
  stack: {precision: auto, linearise: auto}
  integrate: {kind: point, intensities: divide}
  probe_unwrap: {resolution: [128, 64]}
  find_lights: {method: masks, mask_set: auto, direction: centroid}
  lighting_basis: {threshold: 0.5, residual: true}
  optimise: {space: original, solver: nnls, basis: probes}
  background: {enabled: true, fov_deg: 53.13}
  frames: {fps: 30}
render:
  envmaps: [envmaps/tiny_sky.hdr]
  working_resolution: [128, 64]
  rotations: 8
  exposure_stops: 0
  normalise: none
outputs: {exr: half, png: true, video: auto, contact_sheet: true}
