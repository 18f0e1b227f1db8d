# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: x
camera: {response: linear, fov_deg: 40, focal_mm: 50, sensor_mm: 36}
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
