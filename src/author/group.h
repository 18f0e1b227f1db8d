#pragma once
/// `relight-pipeline init`, step 2: pictures grouped into lighting conditions and their
/// exposure brackets, or into a light stage's image sequence. Each grouping says how it was
/// decided, for the manifest's comments and the table init prints.
#include <optional>
#include <string>
#include <vector>

#include "author/scan.h"

namespace relight::author {

/// What kind of capture the folder is (the pipeline it is for).
enum class CaptureKind { office_room, free_form, light_stage };

/// A picture's exposure time and where it came from ("EXIF", "RAW metadata", or unset).
struct ShutterGuess {
  std::optional<double> seconds;
  std::string source;
};

/// The exposure time `p` carries, if any.
ShutterGuess shutter_of(const Picture& p);

/// One lighting condition: its object brackets (capture order) and, when the mirror ball was
/// photographed apart, its probe pictures.
struct ConditionGuess {
  std::string id;
  std::vector<const Picture*> brackets;
  std::vector<const Picture*> probe;  ///< empty: the ball is looked for in the brackets
  std::string grouped_by;             ///< how the pictures were put together
};

/// A light stage's images (one per light) in light order.
struct LightStageGuess {
  std::vector<const Picture*> images;
  std::string pattern;  ///< "name{i}.ext" when the names are prefix + index + suffix, else ""
  int start = 0;
  std::string grouped_by;
};

/// The folder's grouping.
struct Grouping {
  std::vector<ConditionGuess> conditions;
  std::optional<LightStageGuess> light_stage;
  const Picture* object_mask = nullptr;  ///< a picture named like "*mask*"
};

/// Groups `pictures` (scan_folder's, kept alive by the caller). Office room and free form:
/// by name when the names have two or more prefixes (the stem without trailing digits and
/// separators; "lamp_ball" is the probe of "lamp"), else by capture time and exposure: a new
/// condition starts when an exposure time repeats, the picture size changes, or more than 30 s
/// pass between EXIF capture times. Free form without brackets: one condition per picture.
/// Light stage: every picture except masks, in index order of the number in its name.
Grouping group_pictures(const std::vector<Picture>& pictures, CaptureKind kind);

/// The stem of `name` without trailing digits and separators ("IMG_0012.JPG" -> "IMG").
std::string name_prefix(const std::string& name);

}  // namespace relight::author
