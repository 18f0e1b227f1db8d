#include "synth/captures.h"

#include "base/error.h"
#include "base/strings.h"
#include "synth/capture_util.h"

namespace relight::synth {

CaptureKind parse_capture_kind(std::string_view name) {
  const std::vector<std::string> names = {"light_stage", "office_room", "free_form"};
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<CaptureKind>(k);
  }
  fail("synth --kind: expected one of {}, found '{}'{}", join(names, ", "), name,
       did_you_mean(name, names));
}

CaptureSummary write_capture(CaptureKind kind, const Scene& scene, const CaptureOptions& options,
                             const std::filesystem::path& out) {
  check_scene(scene, scene.file.empty() ? "scene '" + scene.name + "'" : scene.file.string());
  switch (kind) {
    case CaptureKind::light_stage:
      return write_light_stage(scene, options, out);
    case CaptureKind::office_room:
      return write_office_room(scene, options, out);
    case CaptureKind::free_form:
      return write_free_form(scene, options, out);
  }
  fail("synth: unknown capture kind");
}

}  // namespace relight::synth
