# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
geometry: {view_width: 2}
conditions:
  - id: one
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    lights: [{position: [0, one, 3]}]
