# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: office_room
stages:
  hdr_merge: {weighting: hat}
render:
  envmaps: [../../../captures/sample/masks/window_full.png]
  exposure_stops: 100
