# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: schema-valid, rejected by the C++ checks
capture: x
light_stage:
  directions: data/lights3.txt
  images: [../../../captures/sample/images/lamp_0.png, ../../../captures/sample/images/lamp_1.png]
