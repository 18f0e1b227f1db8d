# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: the schema cannot say that a light given by position needs the geometry
capture: x
conditions:
  - id: one
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    lights: [{position: [0, 1, 3]}]
  - id: two
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    lights: [{position: [1, 0, 3]}]
