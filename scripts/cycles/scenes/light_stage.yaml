# The light-stage benchmark scene (bench accuracy renders it into its cache).
kind: light_stage
size: [64, 64]
samples: 32
lights: 128
min_y: -0.5
sun_angle_deg: 0.5
truth:
  envmaps: [../../../captures/envmaps/rooitou_park_256.hdr,
            ../../../captures/envmaps/st_fagans_interior_256.hdr,
            ../../../captures/envmaps/studio_small_03_256.hdr]
  rotations_deg: [0, 120, 240]
  samples: 1024
