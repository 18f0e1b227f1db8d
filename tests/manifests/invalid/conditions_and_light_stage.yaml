# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
light_stage:
  directions: data/lights3.txt
  images: [../../../captures/sample/images/lamp_0.png, ../../../captures/sample/images/lamp_1.png, ../../../captures/sample/images/dark_0.png]
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
