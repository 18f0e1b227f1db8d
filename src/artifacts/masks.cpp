#include "artifacts/masks.h"

#include <algorithm>
#include <cassert>

#include "base/error.h"
#include "io/image_io.h"

namespace relight::artifacts {

std::size_t MaskBasis::pixels(int k) const {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  const auto begin = member.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(k) * n);
  return static_cast<std::size_t>(std::count(begin, begin + static_cast<std::ptrdiff_t>(n), 1));
}

void write_masks(const std::filesystem::path& path, const MaskBasis& basis) {
  assert(basis.count >= 1 && basis.width >= 1 && basis.height >= 1 &&
         basis.member.size() == static_cast<std::size_t>(basis.count) * basis.height * basis.width);
  std::vector<float> member(basis.member.begin(), basis.member.end());
  io::write_array(
      path,
      {io::DType::f32,
       {static_cast<std::uint64_t>(basis.count), static_cast<std::uint64_t>(basis.height),
        static_cast<std::uint64_t>(basis.width)}},
      member.data());
}

MaskBasis read_masks(const std::filesystem::path& path) {
  const io::MappedArray m(path);
  if (m.dtype() != io::DType::f32 || m.shape().size() != 3)
    fail("{}: expected an f32 mask array [masks, height, width]", path.string());
  MaskBasis b;
  b.count = static_cast<int>(m.shape()[0]);
  b.height = static_cast<int>(m.shape()[1]);
  b.width = static_cast<int>(m.shape()[2]);
  const float* v = m.f32();
  b.member.resize(m.element_count());
  for (std::size_t q = 0; q < b.member.size(); ++q) {
    if (v[q] != 0.0f && v[q] != 1.0f)
      fail("{}: element {} is {}, expected 0 or 1 (a mask member flag)", path.string(), q, v[q]);
    b.member[q] = v[q] == 1.0f ? 1 : 0;
  }
  return b;
}

}  // namespace relight::artifacts
