# yaml-language-server: $schema=../schemas/pipeline.schema.json
# Office-room relighting (thesis chapter 5): HDR merge of every condition's brackets (object and
# probe), exposure and colour scaling, overlap and indirect-light removal, a lighting basis of
# per-condition masks with the dark room's residual mask (or Voronoi cells of found light
# directions), optional optimisation of the weights, relit frames.
#   relight-pipeline run pipelines/office_room.yaml --capture CAPTURE.yaml --out out/
# On a capture of brackets alone (captures/memorial_debevec) it just merges them: out/hdr/<id>.exr.
# Try: --set stages.optimise.space=pca, --set stages.find_lights.method=importance,
#      --set stages.find_lights.mask_set=high_freq, --set render.rotations=36
pipeline: office_room
description: Office-room relighting with masks (auto mask set) and original-space optimisation.
stages:
  hdr_merge: {weighting: hat, domain: linear}
  probe_unwrap: {resolution: [128, 64]}
  find_lights: {method: masks, mask_set: auto, direction: centroid, samples: 4096, clusters: 1}
  lighting_basis: {threshold: 0.5, residual: true}
  optimise: {space: original, solver: nnls}
render:
  envmaps: [envmaps/tiny_sky.hdr]
  working_resolution: [128, 64]
  rotations: 8
  exposure_stops: 0
  normalise: max_channel_sum
outputs: {exr: half, png: true, video: auto, contact_sheet: true}
