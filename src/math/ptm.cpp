#include "math/ptm.h"

namespace relight::math {

void ptm_terms(Vec3 l, double* out) {
  const double u = l.x, v = l.y;
  out[0] = u * u;
  out[1] = v * v;
  out[2] = u * v;
  out[3] = u;
  out[4] = v;
  out[5] = 1.0;
}

}  // namespace relight::math
