# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: the schema cannot say that a light stage's geometry goes under light_stage
capture: x
geometry: {view_width: 2}
light_stage:
  positions: ../valid/data/positions2.txt
  geometry: {view_width: 2}
  images: [../../../captures/sample/images/lamp_0.png, ../../../captures/sample/images/lamp_1.png]
