# yaml-language-server: $schema=../../schemas/capture.schema.json
# The UW photometric-stereo 'buddha' (Seitz / Goldman psmImages; see ../../../shared/data/README.md):
# 12 images of one distant light each, 8-bit TGA with a display gamma, lights.txt in our
# convention (unit vectors from the surface toward the light, x right, y up, +z toward the
# camera), no per-light intensities (equal). The data stays in ../shared/data; where that
# folder is absent this manifest does not validate, and tests/e2e/light_stage_uw_psm.sh skips.
#   relight-pipeline run pipelines/light_stage.yaml --capture captures/uw_psm/buddha.yaml
capture: uw_psm_buddha
description: "UW photometric stereo 'buddha': 12 lights from the camera's side, 512x340 TGA."
object_mask: ../../../shared/data/reflectance/uw_psm/psmImages/buddha/buddha.mask.tga
light_stage:
  directions: ../../../shared/data/reflectance/uw_psm/psmImages/lights.txt
  convention: from_object
  pattern: ../../../shared/data/reflectance/uw_psm/psmImages/buddha/buddha.{i}.tga
  count: 12
  gamma: 2.2
