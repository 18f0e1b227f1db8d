#pragma once
/// The editor page's fixed parts (edit_script.cpp): its style sheet, the body around the
/// conditions (tools, export area) and the script that builds the panels, edits and exports.

namespace relight::edit {

/// Contents of the page's <style> element.
extern const char* const kEditStyle;

/// The page body before its data: the tool bar, the conditions' container and the export
/// area (#export-button, #exported-manifest, #downloads).
extern const char* const kEditBody;

/// The page's script. It reads the JSON of #edit-data (edit_page.cpp), draws each condition's
/// probe with the selected mask set and its lights on a canvas (#canvas-K, K the condition's
/// index), edits them from pointer events, and on export writes the manifest text into
/// #exported-manifest and one Blob download link per file into #downloads (data-path: the path
/// beside the manifest). window.relightEdit exposes the state for tests.
extern const char* const kEditScript;

}  // namespace relight::edit
