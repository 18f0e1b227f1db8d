# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: schema-valid, rejected by the C++ checks
capture: x
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    probe: {image: ../../../captures/sample/images/window_full_ball.png, circle: [3.5, 3.5, 6]}
