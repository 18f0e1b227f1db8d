# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
light_stage:
  directions: data/lights3.txt
  convention: towards_object
  images: [../../../captures/sample/images/lamp_0.png, ../../../captures/sample/images/lamp_1.png, ../../../captures/sample/images/dark_0.png]
