# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
light_stage:
  positions: ../valid/data/positions2.txt
  geometry: {view_width: 2, box: {min: [-1, -1], max: [1, 1, 0.2]}}
  images: [../../../captures/sample/images/lamp_0.png, ../../../captures/sample/images/lamp_1.png]
