# yaml-language-server: $schema=../../schemas/scene.schema.json
# A textured egg (thesis 5.3.2: "a very diffuse texture"), slightly glossy, filling most of a
# square frame. Used by `relight-pipeline synth` when no --scene is given.
scene: egg
seed: 7
image: {width: 256, height: 256}
camera: {centre: [0, 0], width: 2.4}
background: [0.0, 0.0, 0.0]
objects:
  - id: egg
    shape: ellipsoid
    centre: [0.0, -0.05, 0.0]
    radii: [0.72, 0.95, 0.72]
    albedo:
      pattern: noise
      colours: [[0.80, 0.64, 0.46], [0.52, 0.38, 0.26]]
      frequency: 3.0
      seed: 11
    specular: {colour: [0.05, 0.05, 0.05], roughness: 0.3}
