# yaml-language-server: $schema=../../schemas/scene.schema.json
# A white Lambertian sphere: under a uniform env of radiance L it has radiance L everywhere it
# is seen, which makes it the simplest end-to-end check of a relighting pipeline.
scene: white_sphere
image: {width: 128, height: 128}
camera: {width: 2.6}
objects:
  - id: sphere
    shape: sphere
    centre: [0, 0, 0]
    radius: 1
    albedo: {pattern: constant, colours: [[1, 1, 1]]}
