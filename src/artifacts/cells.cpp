#include "artifacts/cells.h"

#include <cassert>
#include <cmath>

#include "base/error.h"
#include "io/image_io.h"

namespace relight::artifacts {

void write_cell_map(const std::filesystem::path& path, const CellMap& cells) {
  assert(cells.width >= 1 && cells.height >= 1 &&
         cells.cell.size() == static_cast<std::size_t>(cells.width) * cells.height);
  std::vector<float> v(cells.cell.begin(), cells.cell.end());
  io::ArrayHeader h{
      io::DType::f32,
      {static_cast<std::uint64_t>(cells.height), static_cast<std::uint64_t>(cells.width)}};
  io::write_array(path, h, v.data());
}

CellMap read_cell_map(const std::filesystem::path& path, int light_count) {
  io::MappedArray a(path);
  if (a.dtype() != io::DType::f32 || a.shape().size() != 2)
    fail("{}: expected a 2-d f32 array of cell indices", path.string());
  CellMap m;
  m.height = static_cast<int>(a.shape()[0]);
  m.width = static_cast<int>(a.shape()[1]);
  const float* v = a.f32();
  m.cell.resize(a.element_count());
  for (std::size_t p = 0; p < m.cell.size(); ++p) {
    if (!(v[p] >= 0.0f && v[p] < static_cast<float>(light_count)) || v[p] != std::floor(v[p]))
      fail("{}: element {} is {}, expected a light index in [0, {})", path.string(), p, v[p],
           light_count);
    m.cell[p] = static_cast<std::int32_t>(v[p]);
  }
  return m;
}

}  // namespace relight::artifacts
