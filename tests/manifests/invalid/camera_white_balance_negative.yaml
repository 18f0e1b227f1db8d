# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
camera:
  response: linear
  white_balance: [2.0, -1, 1.5]
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
