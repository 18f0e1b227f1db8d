# yaml-language-server: $schema=../../schemas/capture.schema.json
# A tiny hand-written office-room capture (8x6 object images, 8x8 mirror balls, 16x8 masks):
# it exercises every part of the format and validates cleanly; it is not meant to relight well.
capture: sample
description: Four lighting conditions of a small office, two brackets each.
camera:
  response: gamma
  gamma: 2.2
object_mask: masks/object.png
colour_patches:
  - {name: wall, rect: [0, 0, 2, 2]}
conditions:
  - id: window_full
    description: Right window fully open
    role: reference
    overlap_of: window_half          # this is the full window; window_half is its lower half
    brackets:
      - {image: images/window_full_0.png, shutter: 1/60}
      - {image: images/window_full_1.png, shutter: 1/15}
    aperture: f/8
    iso: 100
    probe: {image: images/window_full_ball.png, circle: [3.5, 3.5, 3]}
  - id: window_half
    description: Right window, lower half open
    images: [images/window_half_0.png, images/window_half_1.png]
    shutters: [1/30, 1/8]
    aperture: f/8
    iso: 100
    probe: {image: images/window_half_ball.png, circle: [3.5, 3.5, 3]}
  - id: lamp
    description: Desk lamp (orange)
    tinted: true
    shutter: 1/4                     # the 0-stop exposure of the brackets below
    brackets:
      - {image: images/lamp_0.png, stops: -2}
      - {image: images/lamp_1.png, stops: 0}
    aperture: 8
    iso: 100
    probe: {image: images/lamp_ball.png, circle: [3.5, 3.5, 3]}
    lights:
      - {name: bulb, theta: 60, phi: -45}
  - id: dark
    description: All lights off (indirect light only)
    role: dark_room
    brackets:
      - {image: images/dark_0.png, shutter: 1/2}
      - {image: images/dark_1.png, shutter: 2s}
    aperture: f/8
    iso: 100
    probe: {image: images/dark_ball.png, circle: [3.5, 3.5, 3]}
mask_sets:
  low_freq:
    window_full: masks/window_full.png
    window_half: masks/window_half.png
    lamp: masks/lamp.png
    dark: masks/dark.png
