# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: schema-valid, rejected by the C++ checks
capture: x
conditions:
  - id: full
    role: reference
    brackets:
      - {image: data/not_an_image.png, shutter: 1/60}
