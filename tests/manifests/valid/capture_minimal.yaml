# yaml-language-server: $schema=../../../schemas/capture.schema.json
# The least a capture needs: a name and one reference condition with one bracket.
capture: minimal
conditions:
  - id: only
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
