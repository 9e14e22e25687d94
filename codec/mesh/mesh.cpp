#include "patchwave/mesh.h"

namespace patchwave {

Box3 boundingBox(const std::vector<Vec3>& positions) {
  Box3 box;
  for (const Vec3& p : positions) box.extend(p);
  return box;
}

}  // namespace patchwave
