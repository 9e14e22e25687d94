#include "geometry.h"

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
  const std::vector<Vec3> normals = vertexNormals(positions, faces);
  out->resize(positions.size() * 3);
  float* p = out->data();
  for (const Vec3& n : normals) {
    const bool none = n.x() == 0 && n.y() == 0 && n.z() == 0;  // a renderer needs some unit vector
    *p++ = none ? 0.f : float(n.x());
    *p++ = none ? 0.f : float(n.y());
    *p++ = none ? 1.f : float(n.z());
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
