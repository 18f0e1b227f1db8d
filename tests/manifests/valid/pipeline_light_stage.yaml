# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: light_stage
stages:
  integrate: {kind: point}
  relight: {}
  background: {enabled: false}
  frames: {fps: 24}
  evaluate: {sigma_deg: 10}
render:
  envmaps: [../../../captures/sample/masks/dark.png]
  rotations: [0, 45.5, -90]
outputs: {video: false}
