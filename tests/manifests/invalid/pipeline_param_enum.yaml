# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: office_room
stages:
  integrate: {kind: gausian}
render:
  envmaps: [../../../captures/sample/masks/window_full.png]
