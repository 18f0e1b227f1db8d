# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: office_room
stages:
  integrate: {knd: point}
render:
  envmaps: [../../../captures/sample/masks/window_full.png]
