# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: broken
conditions: [
  - id: a
