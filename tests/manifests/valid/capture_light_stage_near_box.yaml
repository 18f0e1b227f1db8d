# yaml-language-server: $schema=../../../schemas/capture.schema.json
# Near lights with a bounding box instead of the plane: each pixel's ray meets the box's top
# face, or the plane through its centre where it misses.
capture: near_box
light_stage:
  positions: data/positions2.txt
  geometry:
    view_width: 2
    centre: [0, 0]
    box: {min: [-0.8, -0.6, -0.1], max: [0.8, 0.6, 0.2]}
  images: [../../../captures/sample/images/lamp_0.png, ../../../captures/sample/images/lamp_1.png]
