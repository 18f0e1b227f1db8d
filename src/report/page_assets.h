#pragma once
/// The run report's fixed page parts: its style sheet and its two scripts. The page works
/// without scripts (it shows the first rotation's weights); with them it can show any.

namespace relight::report {

/// The <style> element of every report page (run and failure pages).
extern const char* const kPageStyle;

/// The weights viewer: shows any rotation's weights (bar chart, weight map, heat-strip marker)
/// from the data of the page's .wviewer elements (figures_weights.cpp).
extern const char* const kWeightsViewerScript;

/// Marks every image and video as loaded or not (#load-status), for people and for the
/// headless-browser test.
extern const char* const kLoadCheckScript;

}  // namespace relight::report
