# yaml-language-server: $schema=../../../schemas/capture.schema.json
# semantic-only: schema-valid, rejected by the C++ checks
capture: x
conditions:
  - id: full
    role: reference
    images: [../../../captures/sample/images/window_full_0.png, ../../../captures/sample/images/window_full_1.png]
    shutters: [1/60, 1/15, 1/4]
