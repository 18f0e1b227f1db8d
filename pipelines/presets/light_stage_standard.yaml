# yaml-language-server: $schema=../../schemas/pipeline.schema.json
# Quality preset "standard" of pipelines/light_stage.yaml (the same settings): for review.
#   relight-pipeline run pipelines/presets/light_stage_standard.yaml --capture CAPTURE.yaml
# Object images at capture resolution (image_scale 1), env maps integrated at 128x64, exact
# stack (8-bit codes with their linearisation table, or float), point integration, half EXR + PNG frames, contact
# sheet and a video when ffmpeg is installed, leave-one-light-out evaluation of the capture.
# Measured against draft and final by `relight-pipeline bench tradeoff` (README, "Quality presets").
pipeline: light_stage
description: Light-stage relighting, standard quality (128x64 env map, exact stack).
stages:
  stack: {precision: auto, linearise: auto}
  integrate: {kind: point, intensities: divide}
  background: {enabled: true, fov_deg: 53.13}
  frames: {fps: 30}
  evaluate: {interpolation: [nearest, gaussian], sigma_deg: 10}
render:
  envmaps: [../envmaps/tiny_sky.hdr]
  working_resolution: [128, 64]
  image_scale: 1
  rotations: 24
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: half, png: true, video: auto, contact_sheet: true}
