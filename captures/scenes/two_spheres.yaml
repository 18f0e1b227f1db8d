# yaml-language-server: $schema=../../schemas/scene.schema.json
# Two spheres side by side in a wide frame: a glossy checkered one (the "bird" of thesis 5.3.2:
# specular highlights) and a matte striped one. Wide enough for the colour card and the ball.
scene: two_spheres
seed: 3
image: {width: 320, height: 200}
camera: {centre: [0, 0], width: 3.6}
background: [0.01, 0.01, 0.012]
objects:
  - id: glossy
    shape: sphere
    centre: [-0.7, 0.0, 0.0]
    radius: 0.6
    albedo: {pattern: checker, colours: [[0.7, 0.2, 0.15], [0.85, 0.8, 0.7]], frequency: 3}
    specular: {colour: [0.12, 0.12, 0.12], roughness: 0.12}
  - id: matte
    shape: sphere
    centre: [0.7, -0.1, -0.2]
    radius: 0.55
    albedo: {pattern: stripes, colours: [[0.2, 0.45, 0.7], [0.9, 0.9, 0.85]], frequency: 4}
