# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: the schema cannot say that the plane is not seen edge-on (normal z != 0)
capture: x
light_stage:
  positions: ../valid/data/positions2.txt
  geometry: {view_width: 2, plane: {normal: [1, 0, 0]}}
  images: [../../../captures/sample/images/lamp_0.png, ../../../captures/sample/images/lamp_1.png]
