# yaml-language-server: $schema=../../../schemas/capture.schema.json
# A light stage with an image pattern: lamp_0.png, lamp_1.png.
capture: stage
camera: {response: linear}
light_stage:
  directions: data/lights2.txt
  intensities: data/intensities2.txt
  convention: toward_object
  pattern: ../../../captures/sample/images/lamp_{i}.png
  count: 2
  gamma: 1
