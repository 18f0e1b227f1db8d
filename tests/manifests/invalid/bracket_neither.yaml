# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: the schema allows a bracket without shutter or stops (EXIF); this PNG has no EXIF exposure time
capture: x
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png}
