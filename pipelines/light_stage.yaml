# yaml-language-server: $schema=../schemas/pipeline.schema.json
# Light-stage relighting (thesis chapter 4) for any capture with a light_stage section:
#   relight-pipeline synth --kind light_stage --lights 128 --size 96x64 --out /tmp/ls
#   relight-pipeline run pipelines/light_stage.yaml --capture /tmp/ls/capture.yaml --out /tmp/ls-out
# Graph: directions, stack, then per env map cells (Voronoi) -> weights (all rotations) ->
# relight (one BLAS product per colour plane) -> background -> frames; leave-one-light-out
# evaluation of the capture itself. Change the rotation count with --set render.rotations=N:
# only weights, relight, background and frames rerun.
pipeline: light_stage
description: Relight a light-stage capture under an env map, all rotations from one matrix product.
stages:
  stack: {precision: auto, linearise: auto}
  integrate: {kind: point, intensities: divide}
  background: {enabled: true, fov_deg: 53.13}
  frames: {fps: 30}
  evaluate: {interpolation: [nearest, gaussian], sigma_deg: 10}
  # The lighting model: voronoi (the thesis's), lambertian | ptm | hsh | rbf (fitted per pixel),
  # or auto (cross-validation on the capture picks): --set stages.basis.kind=auto
  basis: {kind: voronoi}
render:
  envmaps: [envmaps/tiny_sky.hdr]
  working_resolution: [128, 64]
  rotations: 24
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: half, png: true, video: auto, contact_sheet: true}
