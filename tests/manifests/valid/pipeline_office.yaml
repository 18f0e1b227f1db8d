# yaml-language-server: $schema=../../../schemas/pipeline.schema.json
pipeline: office_room
description: every section, with non-default values
stages:
  hdr_merge: {weighting: hat, saturation: 0.95, samples: 100}
  colour_scale: {statistic: median}
  subtract: {indirect: true, overlaps: true}
  probe_unwrap: {resolution: [64, 32]}
  find_lights: {method: masks, mask_set: auto}
  lighting_basis: {threshold: 0.5}
  optimise: {space: pca, solver: nnls, components: 3}
render:
  envmaps: [../../../pipelines/envmaps/tiny_sky.hdr, ../../../captures/envmaps/studio_small_03_256.hdr]
  working_resolution: [32, 16]
  rotations: 8
  exposure_stops: -1.5
  normalise: none
outputs: {exr: float, png: false, video: auto, contact_sheet: true}
