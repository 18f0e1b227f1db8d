# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: office_room
stages:
  integrate: {kind: gaussian, sigma: -1}
render:
  envmaps: [../../../captures/sample/masks/window_full.png]
