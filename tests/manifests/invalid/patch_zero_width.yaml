# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
colour_patches:
  - {rect: [0, 0, 0, 2]}
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
