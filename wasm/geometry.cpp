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
  // vertexNormals' sums, normalised by one division a vertex rather than three (a
  // renderer's normals are floats: the last bits of a double do not reach them).
  const std::vector<Vec3> sum = faceNormalSums(positions, faces);
  out->resize(positions.size() * 3);
  float* p = out->data();
  for (const Vec3& n : sum) {
    const double length = std::sqrt(n.squaredNorm());
    if (!(length > 0)) {  // a renderer needs some unit vector
      *p++ = 0.f, *p++ = 0.f, *p++ = 1.f;
      continue;
    }
    const double inverse = 1.0 / length;
    *p++ = float(n.x() * inverse);
    *p++ = float(n.y() * inverse);
    *p++ = float(n.z() * inverse);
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
