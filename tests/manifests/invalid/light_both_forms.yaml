# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    lights:
      - {theta: 30, phi: 10, pixel: [1, 2]}
