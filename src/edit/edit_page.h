#pragma once
/// The mask and light editor page of `relight-pipeline edit` (issue 19 item 3): one
/// self-contained HTML file (images as data URIs, script inline, no server) showing each
/// condition's probe unwrapped to lat-long and tone-mapped, with its masks (every mask set of
/// the capture) and light selections. In the browser the user paints and erases masks, adds,
/// moves and deletes light points and rectangles, sets roles, and exports the capture
/// manifest (only its `conditions:` and `mask_sets:` sections rewritten) and the mask PNGs as
/// download links. The page's script is edit_script.cpp.
#include <filesystem>
#include <string>

namespace relight::edit {

/// What the page is made of.
struct EditPageOptions {
  /// Lat-long width of the editing grid (height width / 2) when the capture has no masks;
  /// 0: 128 (pipelines/office_room.yaml's probe_unwrap resolution). With masks the grid is
  /// the masks' size, and a width that differs is an error.
  int width = 0;
};

/// The page and what it shows.
struct EditPage {
  std::string html;
  int width = 0, height = 0;  ///< the lat-long editing grid (light pixels and rectangles, masks)
  int conditions = 0;         ///< conditions shown
  int probes = 0;             ///< of them with a probe image
  int masks = 0;              ///< mask images read (all sets)
};

/// Builds the editor page of the capture manifest `capture`. The capture must validate
/// (manifest::load_capture; its problems are the error). Each probe shows its middle bracket,
/// unwrapped by math::latlong_from_ball (or the perspective view when the camera gives a field
/// of view; a ball without circle is found by math::find_mirror_ball) or resampled when it is
/// a lat-long map. Throws UserError naming the file when it does not exist, is a light-stage
/// capture or has no condition with a probe.
EditPage make_edit_page(const std::filesystem::path& capture, const EditPageOptions& options);

}  // namespace relight::edit
