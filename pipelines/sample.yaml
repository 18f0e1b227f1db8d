# yaml-language-server: $schema=../schemas/pipeline.schema.json
# A sample office-room pipeline, for captures/sample/capture.yaml:
#   relight-pipeline validate pipelines/sample.yaml captures/sample/capture.yaml
#   relight-pipeline run pipelines/sample.yaml --capture captures/sample/capture.yaml
# Stages not listed run with their defaults when the capture needs them.
pipeline: office_room
description: Relight the tiny sample capture under a 16x8 sky, four rotations.
stages:
  hdr_merge: {weighting: hat}
  probe_unwrap: {resolution: [32, 16]}
  find_lights: {method: masks, mask_set: auto}
render:
  envmaps: [envmaps/tiny_sky.hdr]
  working_resolution: [32, 16]
  rotations: 4
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: half, png: true, video: auto, contact_sheet: true}
