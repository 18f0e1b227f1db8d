# The office-room benchmark scene (bench accuracy renders it into its cache).
kind: office
size: [96, 96]
samples: 128
clamp_indirect: 10
caustics: false
probe_size: 96
mask_width: 128
noise: true
seed: 1
truth:
  envmaps: [../../../captures/envmaps/rooitou_park_256.hdr,
            ../../../captures/envmaps/st_fagans_interior_256.hdr,
            ../../../captures/envmaps/studio_small_03_256.hdr]
  rotations_deg: [0, 120, 240]
  samples: 512
