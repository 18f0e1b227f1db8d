# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: a white balance for brackets that are not camera RAW files
capture: x
camera: {response: srgb, white_balance: daylight}
conditions:
  - id: full
    role: reference
    brackets:
      - {image: ../../../captures/sample/images/window_full_0.png, shutter: 1/60}
