# yaml-language-server: $schema=../../../schemas/capture.schema.json
name: egg
