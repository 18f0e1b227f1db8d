# yaml-language-server: $schema=../../../schemas/capture.schema.json
# Every alternative form: calibrate response, stops lists, probe brackets, lat-long probe,
# pixel and rectangle light selections, invalid pixels, ground truth.
capture: forms
camera: {response: calibrate, smoothness: 20}
invalid_pixels: {color: [0, 0, 255], mask: ../../../captures/sample/masks/object.png}
object_mask: ../../../captures/sample/masks/object.png
colour_patches:
  - {rect: [0, 0, 8, 6]}
conditions:
  - id: ref
    role: reference
    shutter: 1/8
    images: [../../../captures/sample/images/window_full_0.png, ../../../captures/sample/images/window_full_1.png]
    stops: [-2, "+0"]
    aperture: F5.6
    iso: 200
    probe:
      brackets:
        - {image: ../../../captures/sample/images/window_full_ball.png, shutter: 1.3"}
        - {image: ../../../captures/sample/images/lamp_ball.png, stops: +2/3}
      circle: [4, 4, 4]
  - id: torch
    description: hand-held torch
    tinted: yes
    brackets:
      - {image: ../../../captures/sample/images/lamp_0.png, shutter: 30}
      - {image: ../../../captures/sample/images/lamp_1.png, shutter: 0.5}
    probe: {latlong: ../../../captures/sample/masks/lamp.png}
    lights:
      - {pixel: [3, 2]}
      - {name: shade, rect: [0, 0, 4, 4]}
ground_truth: {scene: data/scene.yaml}
