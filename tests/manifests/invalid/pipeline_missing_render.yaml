# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: light_stage
stages: {}
