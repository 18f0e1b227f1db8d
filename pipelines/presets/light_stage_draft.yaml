# yaml-language-server: $schema=../../schemas/pipeline.schema.json
# Quality preset "draft" of pipelines/light_stage.yaml: for framing and quick previews.
#   relight-pipeline run pipelines/presets/light_stage_draft.yaml --capture CAPTURE.yaml
# Object images at half size (render.image_scale 0.5: a quarter of the pixels, so a quarter of
# the stack's memory and of the relighting work; frames W/2 x H/2), env maps integrated at 32x16
# (each Voronoi cell sees a coarse map: small bright sources smear), half-precision stack (half
# the memory again), point integration, PNG previews and a
# contact sheet, no video, no leave-one-light-out evaluation. Measured against standard and
# final by `relight-pipeline bench tradeoff` (README, "Quality presets").
pipeline: light_stage
description: Light-stage relighting, draft quality (32x16 env map, half stack, no video).
stages:
  stack: {precision: f16, linearise: auto}
  integrate: {kind: point, intensities: divide}
  background: {enabled: true, fov_deg: 53.13}
  frames: {fps: 30}
render:
  envmaps: [../envmaps/tiny_sky.hdr]
  working_resolution: [32, 16]
  image_scale: 0.5
  rotations: 24
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: half, png: true, video: false, contact_sheet: true}
