// libFuzzer harness of the array-blob (.rla) reader: the input is written to a scratch file and
// mapped with io::MappedArray; an accepted blob must hold exactly the payload its header
// declares, and every element is read (so a mapping shorter than the header says is caught by
// ASan or SIGBUS). A UserError is the expected answer to a bad blob; anything else is a finding.
#include <cstring>

#include "base/error.h"
#include "fuzz_util.h"
#include "io/image_io.h"

namespace io = relight::io;
namespace fz = relight::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = fz::scratch_dir() / "input.rla";
  fz::write_bytes(file, data, size);
  try {
    const io::MappedArray array(file);
    const auto& shape = array.shape();
    if (shape.empty() || shape.size() > 4) fz::invariant_failed("MappedArray: 0 or > 4 dims");
    const std::uint64_t bytes = array.header().payload_bytes();
    if (bytes + io::kArrayPayloadOffset != size)
      fz::invariant_failed("MappedArray: accepted a file whose size differs from its header");
    volatile float sink = 0.0f;
    if (array.dtype() == io::DType::f32) {
      const float* v = array.f32();
      for (std::uint64_t i = 0; i < array.element_count(); ++i) sink = sink + v[i];
    } else {
      const std::uint16_t* v = array.f16();
      for (std::uint64_t i = 0; i < array.element_count(); ++i)
        sink = sink + io::float_from_half(v[i]);
    }
    // The payload must be the bytes after the 64-byte header, unchanged.
    if (bytes && std::memcmp(array.data(), data + io::kArrayPayloadOffset, bytes) != 0)
      fz::invariant_failed("MappedArray: payload differs from the file's bytes");
  } catch (const relight::UserError&) {
  }
  return 0;
}
