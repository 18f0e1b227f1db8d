# yaml-language-server: $schema=../../schemas/pipeline.schema.json
# Quality preset "final" of pipelines/light_stage.yaml: for delivery.
#   relight-pipeline run pipelines/presets/light_stage_final.yaml --capture CAPTURE.yaml
# Object images at capture resolution (image_scale 1).
# Env maps integrated at 512x256: finer than the bundled 256x128 maps, because the Voronoi
# cells' borders are drawn on this grid (measured: a 64x32 map integrated at 128x64 beats it
# integrated at 64x32; cheap, as weights cost pixels x rotations), exact stack (8-bit codes with
# their linearisation table, or float), point integration,
# float EXR + PNG frames, contact sheet, video when ffmpeg is installed, leave-one-light-out
# evaluation (exhaustive: every light, every object pixel; the other presets sample 64 lights
# and 4096 pixels and state the sampling error). Measured against draft and standard by
# `relight-pipeline bench tradeoff` (README, "Quality presets").
pipeline: light_stage
description: Light-stage relighting, final quality (512x256 env map, exact stack, float frames).
stages:
  stack: {precision: auto, linearise: auto}
  integrate: {kind: point, intensities: divide}
  background: {enabled: true, fov_deg: 53.13}
  frames: {fps: 30}
  evaluate: {interpolation: [nearest, gaussian], sigma_deg: 10, sample_lights: 0, sample_pixels: 0}
render:
  envmaps: [../envmaps/tiny_sky.hdr]
  working_resolution: [512, 256]
  image_scale: 1
  rotations: 24
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: float, png: true, video: auto, contact_sheet: true}
