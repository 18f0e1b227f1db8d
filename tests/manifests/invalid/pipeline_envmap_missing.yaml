# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
# semantic-only: schema-valid, rejected by the C++ checks
pipeline: office_room
stages:
  hdr_merge: {weighting: hat}
render:
  envmaps: [envmaps/nothere.hdr]
