# The free-form benchmark scene (bench accuracy renders it into its cache).
kind: free_form
size: [96, 96]
samples: 32
lights: 48
min_y: -0.2
lamp_angle_deg: 8
ball: {centre: [0.72, 0.7, -0.1], radius: 0.28}
truth:
  envmaps: [../../../captures/envmaps/rooitou_park_256.hdr,
            ../../../captures/envmaps/st_fagans_interior_256.hdr,
            ../../../captures/envmaps/studio_small_03_256.hdr]
  rotations_deg: [0, 120, 240]
  samples: 512
