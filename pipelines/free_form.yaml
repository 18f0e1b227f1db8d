# yaml-language-server: $schema=../schemas/pipeline.schema.json
# Free-form light-stage relighting (thesis 6.1) for a capture with one picture per position of
# a hand-held light and a mirror ball in frame:
#   relight-pipeline synth --kind free_form --conditions 48 --size 96x72 --out /tmp/ff
#   relight-pipeline run pipelines/free_form.yaml --capture /tmp/ff/capture.yaml --out /tmp/ff-out
# Graph: light/<condition> (the light's direction from the mirror ball's highlight: the
# energy centroid, on the sphere, of the brightest connected region, robust to the wide glare of
# a shiny ball, the rim's partial pixels included; a condition's `lights: [{theta, phi}]` or
# `[{ball_pixel: [x, y]}]` overrides it)
# -> directions (out/highlights.json lists each direction and its confidence) -> then as the
# light stage: stack (LDR pictures linearised with the camera's gamma) and, per env map, cells
# (Voronoi) -> weights (point or Gaussian) -> relight (exposure change in f-stops) ->
# background -> frames; truth + metrics.json for synthetic captures.
# Try: --set stages.integrate.kind=gaussian --set stages.integrate.sigma=10,
#      --set render.exposure_stops=2.25 (the thesis's usual brightening), --set render.rotations=36
pipeline: free_form
description: Free-form relighting, light directions from the mirror ball's highlight in every picture.
stages:
  highlight_direction: {quantile: 0.99, peak_fraction: 0.5, min_contrast: 4, min_confidence: 0.01}
  stack: {precision: auto, linearise: auto}
  integrate: {kind: point}
  background: {enabled: true, fov_deg: 53.13}
  frames: {fps: 30}
render:
  envmaps: [envmaps/tiny_sky.hdr]
  working_resolution: [128, 64]
  rotations: 8
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: half, png: true, video: auto, contact_sheet: true}
