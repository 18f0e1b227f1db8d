# yaml-language-server: $schema=../../../schemas/capture.schema.json
# A free-form torch given by position (near lights): every condition's light, with the
# capture's geometry (the same block as light_stage.geometry).
capture: torch
geometry: {view_width: 2, centre: [0, 0], plane: {point: [0, 0, 0.1], normal: [0, 0, 1]}}
conditions:
  - id: one
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    lights: [{position: [0, 1, 3]}]
  - id: two
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    lights: [{position: [1.5, 0.5, 2.5]}]
