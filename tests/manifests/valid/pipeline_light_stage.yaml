# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: light_stage
stages:
  find_lights: {method: file}
  lighting_basis: {kind: voronoi}
  integrate: {kind: point}
  relight: {}
  background: {enabled: false}
  frames: {tone_map: srgb, fps: 24}
  evaluate: {metrics: [rmse, psnr]}
render:
  envmaps: [../../../captures/sample/masks/dark.png]
  rotations: [0, 45.5, -90]
outputs: {video: false}
