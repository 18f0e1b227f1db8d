# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
camera: {response: linear, white_balance: tungsten}
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
