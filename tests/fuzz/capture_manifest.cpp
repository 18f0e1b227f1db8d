// libFuzzer harness of the capture-manifest loader (manifest/capture.h): the input is a
// capture manifest's YAML text, written to manifest_sandbox.h's folder and checked with
// check_capture(), then load_capture(). check_capture never throws for a user error, so any
// exception escaping it is a finding; load_capture may throw UserError only, and must agree
// with check_capture on whether the manifest is valid.
#include "base/error.h"
#include "manifest/capture.h"
#include "manifest_sandbox.h"

namespace fz = relight::fuzz;
namespace mf = relight::manifest;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = fz::manifest_dir() / "capture.yaml";
  fz::write_bytes(file, data, size);
  mf::Problems problems;
  const bool valid = mf::check_capture(file, problems).has_value();
  if (valid != problems.empty())
    fz::invariant_failed("check_capture: a manifest with problems returned, or none without");
  (void)problems.str();
  bool loaded = false;
  try {
    (void)mf::load_capture(file);
    loaded = true;
  } catch (const relight::UserError&) {
  }
  if (loaded != valid) fz::invariant_failed("load_capture and check_capture disagree");
  return 0;
}
