#include "stages/voronoi.h"

#include <doctest/doctest.h>

#include "math/latlong.h"
#include "math/sphere.h"
#include "stage_test_helpers.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

TEST_CASE("voronoi: every pixel is in the cell of the nearest light on the sphere") {
  auto dirs = ls_test::fibonacci_directions(40);
  const int w = 48, h = 24;
  CellMap cells = voronoi_cells(dirs, w, h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      math::Vec3 d = math::latlong_pixel_direction(i, j, w, h);
      double best = 10;
      for (std::size_t k = 0; k < dirs.size(); ++k)
        best = std::min(best, math::angle_between(d, dirs[k]));
      // The chosen cell's light is the nearest (up to float ties).
      CHECK(math::angle_between(d, dirs[cells.at(i, j)]) <= best + 1e-6);
    }
}

TEST_CASE("voronoi: the cells are right across the phi = +-pi seam") {
  const int w = 64, h = 32;
  // A just left of the seam seen from inside (phi = pi - 0.02, the map's right edge); B further
  // in from the left edge (phi = -pi + 0.2); C toward the camera. Column 0 (phi = -pi + pi/64)
  // is 0.069 rad from A across the seam but 0.151 from B: a planar Voronoi diagram on the map
  // would give it to B, whose pixel is 3 columns away, instead of A, 63 columns away.
  std::vector<math::Vec3> dirs = {math::direction_from_angles(math::kPi / 2, math::kPi - 0.02),
                                  math::direction_from_angles(math::kPi / 2, -math::kPi + 0.2),
                                  {0, 0, 1}};
  CellMap cells = voronoi_cells(dirs, w, h);
  for (int j = h / 2 - 2; j < h / 2 + 2; ++j) {
    CHECK(cells.at(0, j) == 0);
    CHECK(cells.at(w - 1, j) == 0);
    CHECK(cells.at(4, j) == 1);
    CHECK(cells.at(w / 2, j) == 2);
  }
}

TEST_CASE("voronoi: the cells are right at the poles") {
  const int w = 64, h = 32;
  // A almost at the north pole on the +z side, B 0.3 rad from the pole on the -z side. Every
  // pixel of the top row is nearer A through the pole (at most theta_0 + 0.05 = 0.099 rad)
  // than B (at least 0.3 - 0.049), although at phi = pi B's pixel is 3 rows below while A's
  // is half the map away.
  std::vector<math::Vec3> dirs = {math::direction_from_angles(0.05, 0.0),
                                  math::direction_from_angles(0.3, math::kPi),
                                  {0, -1, 0}};
  CellMap cells = voronoi_cells(dirs, w, h);
  for (int i = 0; i < w; ++i) {
    CHECK(cells.at(i, 0) == 0);
    CHECK(cells.at(i, h - 1) == 2);
  }
  // And the cell of B holds the pixel at its own direction.
  auto pb = math::latlong_pixel_from_direction(dirs[1], w, h);
  CHECK(cells.at(pb.i, pb.j) == 1);
}

TEST_CASE("voronoi: a sub-pixel offset samples the map at u + offset") {
  auto dirs = ls_test::fibonacci_directions(30);
  const int w = 32, h = 16;
  // Offset 1 must equal the plain cells shifted by one column.
  CellMap a = voronoi_cells(dirs, w, h, 1.0);
  CellMap b = voronoi_cells(dirs, w, h, 0.0);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) CHECK(a.at(i, j) == b.at((i + 1) % w, j));
}
