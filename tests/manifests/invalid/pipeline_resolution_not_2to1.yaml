# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
# semantic-only: schema-valid, rejected by the C++ checks
pipeline: office_room
stages:
  hdr_merge: {weighting: hat}
render:
  envmaps: [../../../captures/sample/masks/window_full.png]
  working_resolution: [512, 512]
