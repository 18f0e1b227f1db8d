# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: office_room
stages:
  integrat: {kind: point}
render:
  envmaps: [../../../captures/sample/masks/window_full.png]
