# yaml-language-server: $schema=../../schemas/pipeline.schema.json
# Quality preset "final" of pipelines/office_room.yaml: for delivery.
#   relight-pipeline run pipelines/presets/office_room_final.yaml --capture CAPTURE.yaml
# Object images at capture resolution (image_scale 1), probes unwrapped to 256x128, env maps
# projected at 256x128, weights optimised in original
# space (eq. 5.12, exact non-negative least squares), float EXR + PNG frames, contact sheet,
# video when ffmpeg is installed. Measured against draft and standard by `relight-pipeline
# bench tradeoff` (README, "Quality presets").
pipeline: office_room
description: Office-room relighting, final quality (256x128 probes and env map, optimised).
stages:
  hdr_merge: {weighting: hat, domain: linear}
  probe_unwrap: {resolution: [256, 128]}
  find_lights: {method: masks, mask_set: auto, direction: centroid, samples: 4096, clusters: 1}
  lighting_basis: {threshold: 0.5, residual: true}
  optimise: {space: original, solver: nnls}
render:
  envmaps: [../envmaps/tiny_sky.hdr]
  working_resolution: [256, 128]
  image_scale: 1
  rotations: 8
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: float, png: true, video: auto, contact_sheet: true}
