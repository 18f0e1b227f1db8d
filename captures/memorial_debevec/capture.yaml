# yaml-language-server: $schema=../../schemas/capture.schema.json
# Debevec and Malik's Stanford Memorial Church sequence (SIGGRAPH 97): 16 film scans one stop
# apart, 32 s .. 1/1024 s at f/8 (see ../shared/data/README.md, section 1a). The folder lives
# beside the checkout, so paths are relative to this manifest; the pure-blue border pixels
# (shifted image borders) must not be used in the HDR assembly: invalid_pixels says so.
#   relight-pipeline validate captures/memorial_debevec/capture.yaml
capture: memorial_debevec
description: Stanford Memorial Church, 16 exposures (Kodak Gold 100 film scans), images by Paul Debevec.
camera:
  response: calibrate      # film: recover the curve from the brackets (Debevec-Malik)
  smoothness: 50
invalid_pixels:
  color: [0, 0, 255]       # Debevec's README: pure blue marks shifted border areas
conditions:
  - id: memorial
    description: The church interior, one lighting condition
    role: reference
    aperture: f/8
    iso: 100
    brackets:
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0061.png, shutter: 32}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0062.png, shutter: 16}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0063.png, shutter: 8}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0064.png, shutter: 4}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0065.png, shutter: 2}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0066.png, shutter: 1}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0067.png, shutter: 1/2}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0068.png, shutter: 1/4}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0069.png, shutter: 1/8}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0070.png, shutter: 1/16}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0071.png, shutter: 1/32}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0072.png, shutter: 1/64}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0073.png, shutter: 1/128}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0074.png, shutter: 1/256}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0075.png, shutter: 1/512}
      - {image: ../../../shared/data/brackets/memorial_debevec/memorial0076.png, shutter: 1/1024}
