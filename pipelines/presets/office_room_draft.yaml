# yaml-language-server: $schema=../../schemas/pipeline.schema.json
# Quality preset "draft" of pipelines/office_room.yaml: for framing and quick previews.
#   relight-pipeline run pipelines/presets/office_room_draft.yaml --capture CAPTURE.yaml
# Object images at half size in the stack (render.image_scale 0.5; HDR merge, colour patches and
# subtraction stay at capture resolution, probes are not scaled), probes unwrapped to 64x32, env
# maps projected on the lighting basis at 32x16, no
# optimisation of the weights, PNG previews and a contact sheet, no video. Measured against
# standard and final by `relight-pipeline bench tradeoff` (README, "Quality presets").
pipeline: office_room
description: Office-room relighting, draft quality (64x32 probes, 32x16 env map, no optimisation).
stages:
  hdr_merge: {weighting: hat, domain: linear}
  probe_unwrap: {resolution: [64, 32]}
  find_lights: {method: masks, mask_set: auto, direction: centroid, samples: 4096, clusters: 1}
  lighting_basis: {threshold: 0.5, residual: true}
render:
  envmaps: [../envmaps/tiny_sky.hdr]
  working_resolution: [32, 16]
  image_scale: 0.5
  rotations: 8
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: half, png: true, video: false, contact_sheet: true}
