# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
light_stage:
  directions: data/lights3.txt
  pattern: images/light.png
  count: 3
