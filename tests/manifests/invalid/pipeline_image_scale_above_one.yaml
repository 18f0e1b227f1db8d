# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: light_stage
stages:
  stack: {precision: f32}
render:
  envmaps: [../../../captures/sample/masks/window_full.png]
  image_scale: 2
