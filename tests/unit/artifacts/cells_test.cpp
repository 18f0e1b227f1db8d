#include "artifacts/cells.h"

#include <doctest/doctest.h>

#include "artifact_test_util.h"
#include "io/image_io.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

namespace {

CellMap sample_cells(int w, int h, int n) {
  CellMap c;
  c.width = w;
  c.height = h;
  for (int q = 0; q < w * h; ++q) c.cell.push_back((q * 7 + q / w) % n);
  return c;
}

void write_values(const std::filesystem::path& p, std::vector<float> v, std::uint64_t h,
                  std::uint64_t w) {
  io::write_array(p, {io::DType::f32, {h, w}}, v.data());
}

}  // namespace

TEST_CASE("cells: round trip keeps the size and every index, row-major top row first") {
  ScratchDir dir;
  const CellMap c = sample_cells(9, 4, 5);
  write_cell_map(dir / "cells.rla", c);
  const CellMap r = read_cell_map(dir / "cells.rla", 5);
  CHECK(r.width == 9);
  CHECK(r.height == 4);
  CHECK(r.cell == c.cell);
  CHECK(r.at(8, 3) == c.cell[3 * 9 + 8]);
  io::MappedArray a(dir / "cells.rla");
  CHECK(a.shape() == std::vector<std::uint64_t>{4, 9});
}

TEST_CASE("cells: extremes: a 1x1 map, the last light index, and indices out of range") {
  ScratchDir dir;
  const auto p = dir / "cells.rla";
  write_values(p, {2.0f}, 1, 1);
  CHECK(read_cell_map(p, 3).at(0, 0) == 2);
  CHECK(user_error([&] { read_cell_map(p, 2); }) ==
        p.string() + ": element 0 is 2, expected a light index in [0, 2)");
  write_values(p, {0.0f, -1.0f}, 1, 2);
  CHECK(user_error([&] { read_cell_map(p, 3); }) ==
        p.string() + ": element 1 is -1, expected a light index in [0, 3)");
  write_values(p, {0.5f, 1.0f}, 2, 1);
  CHECK(user_error([&] { read_cell_map(p, 3); }) ==
        p.string() + ": element 0 is 0.5, expected a light index in [0, 3)");
}

TEST_CASE("cells: a short, damaged or missing file gives an error naming it") {
  ScratchDir dir;
  const auto p = dir / "cells.rla";
  CHECK(names_file(user_error([&] { read_cell_map(p, 3); }), p));
  write_cell_map(p, sample_cells(8, 4, 3));
  truncate_to(p, 70);
  CHECK(names_file(user_error([&] { read_cell_map(p, 3); }), p));
  const std::vector<float> v(8, 0.0f);
  io::write_array(p, {io::DType::f32, {2, 2, 2}}, v.data());
  CHECK(user_error([&] { read_cell_map(p, 3); }) ==
        p.string() + ": expected a 2-d f32 array of cell indices");
}
