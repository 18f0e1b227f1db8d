# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: schema-valid, rejected by the C++ checks
capture: x
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
  - id: half
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
mask_sets:
  low_freq:
    full: ../../../captures/sample/masks/window_full.png
    half: ../../../captures/sample/masks/object.png
