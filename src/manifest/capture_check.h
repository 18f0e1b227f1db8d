#pragma once
/// The meaning checks of a capture manifest, after its structure is decoded (capture.cpp): ids
/// and references between conditions, the files it names (existing regular files, readable
/// headers, one size per capture), probes, masks, colour patches, light-stage tables (bounds
/// checked at the table's file:line), and EXIF exposure times for brackets without a shutter.
#include "manifest/capture.h"
#include "manifest/decode.h"

namespace relight::manifest::detail {

/// Fills EXIF shutters, then records every problem and warning of `m` in `r` (each naming the
/// manifest's FILE:LINE:COL and field). Skips values that failed to decode.
void check_capture_meaning(Reader& r, CaptureManifest& m);

}  // namespace relight::manifest::detail
