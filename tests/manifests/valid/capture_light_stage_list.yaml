# yaml-language-server: $schema=../../../schemas/capture.schema.json
capture: stage_list
object_mask: ../../../captures/sample/masks/object.png
light_stage:
  directions: data/lights2.txt
  images: [../../../captures/sample/images/dark_0.png, ../../../captures/sample/images/dark_1.png]
