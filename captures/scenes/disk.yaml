# yaml-language-server: $schema=../../schemas/scene.schema.json
# A flat matte disk (a checker albedo, no specular lobe), 2.2x smaller than near lights at 4
# world units: the near-light tests (tests/e2e/near_lights.sh, free_form_near.sh) describe it
# by a plane at its mean depth or by its bounding box.
scene: disk
seed: 3
image: {width: 48, height: 48}
camera: {centre: [0, 0], width: 2.4}
background: [0.0, 0.0, 0.0]
objects:
  - id: disk
    shape: ellipsoid
    centre: [0.0, 0.0, 0.0]
    radii: [0.9, 0.9, 0.06]
    albedo: {pattern: checker, colours: [[0.8, 0.6, 0.4], [0.3, 0.4, 0.5]], frequency: 2.0}
    specular: {colour: [0.0, 0.0, 0.0], roughness: 0.5}
