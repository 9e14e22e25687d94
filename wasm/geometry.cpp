#include "geometry.h"

#include <cmath>

namespace patchwave {

void floatPositions(const std::vector<Vec3>& positions, std::vector<float>* out) {
  out->resize(positions.size() * 3);
  float* p = out->data();
  for (const Vec3& v : positions) {
    *p++ = float(v.x());
    *p++ = float(v.y());
    *p++ = float(v.z());
  }
}

void areaWeightedNormals(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                         std::vector<float>* out) {
  // Summed in double: a float sum over a high-valence fan loses the small faces.
  std::vector<Vec3> sum(positions.size(), Vec3::Zero());
  for (const Triangle& t : faces) {
    const Vec3& a = positions[t[0]];
    const Vec3 n = (positions[t[1]] - a).cross(positions[t[2]] - a);
    for (uint32_t v : t) sum[v] += n;
  }
  out->resize(positions.size() * 3);
  float* p = out->data();
  for (const Vec3& n : sum) {
    const double length = std::sqrt(n.squaredNorm());
    if (length > 0) {
      *p++ = float(n.x() / length);
      *p++ = float(n.y() / length);
      *p++ = float(n.z() / length);
    } else {
      *p++ = 0;
      *p++ = 0;
      *p++ = 1;
    }
  }
}

void vertexPatchIds(const std::vector<Triangle>& faces, int depth, const std::vector<uint16_t>& baseFacePatch,
                    uint32_t vertexCount, std::vector<uint16_t>* out) {
  constexpr uint32_t kUnset = 0xffffffffu;
  std::vector<uint32_t> owner(vertexCount, kUnset);
  for (uint32_t f = 0; f < faces.size(); ++f) {
    const uint32_t base = f >> (2 * depth);
    const uint32_t patch = base < baseFacePatch.size() ? baseFacePatch[base] : 0;
    for (uint32_t v : faces[f])
      if (v < vertexCount && owner[v] == kUnset) owner[v] = patch;
  }
  out->resize(vertexCount);
  for (uint32_t v = 0; v < vertexCount; ++v) (*out)[v] = owner[v] == kUnset ? 0 : uint16_t(owner[v]);
}

}  // namespace patchwave
