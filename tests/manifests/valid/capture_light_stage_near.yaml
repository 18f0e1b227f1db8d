# yaml-language-server: $schema=../../../schemas/capture.schema.json
# A light stage of near lights: positions (world units) and where the pixels lie.
capture: stage_near
camera: {response: linear}
light_stage:
  positions: data/positions2.txt
  geometry: {view_width: 2.4, centre: [0, 0], plane: {point: [0, 0, 0.1], normal: [0, 0, 1]}}
  intensities: data/intensities2.txt
  pattern: ../../../captures/sample/images/lamp_{i}.png
  count: 2
  gamma: 1
