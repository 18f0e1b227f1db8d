# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: the schema cannot say that the geometry needs lights given by position
capture: x
geometry: {view_width: 2}
conditions:
  - id: one
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    lights: [{theta: 30, phi: 10}]
