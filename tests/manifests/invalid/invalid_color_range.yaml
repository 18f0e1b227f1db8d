# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
invalid_pixels: {color: [0, 0, 256]}
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
