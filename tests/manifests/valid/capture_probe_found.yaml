# yaml-language-server: $schema=../../../schemas/capture.schema.json
# A mirror-ball probe without a circle: the probe stages find the ball (math/ball_detect).
capture: x
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
    probe: {image: ../../../captures/sample/images/window_full_ball.png}
