#include "patchwave/mesh.h"

#include <algorithm>
#include <cmath>

namespace patchwave {

Box3 boundingBox(const std::vector<Vec3>& positions) {
  Box3 box;
  for (const Vec3& p : positions) box.extend(p);
  return box;
}

std::vector<Vec3> faceNormalSums(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces) {
  std::vector<Vec3> sum(positions.size(), Vec3::Zero());
  for (const Triangle& t : faces) {
    const Vec3& a = positions[t[0]];
    const Vec3 n = (positions[t[1]] - a).cross(positions[t[2]] - a);
    for (uint32_t v : t) sum[v] += n;
  }
  return sum;
}

std::vector<Vec3> vertexNormals(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces) {
  std::vector<Vec3> sum = faceNormalSums(positions, faces);
  for (Vec3& n : sum) {
    // Explicit sqrt and division: the same operations natively and in WebAssembly.
    const double length = std::sqrt(n.squaredNorm());
    if (length > 0) n = Vec3(n.x() / length, n.y() / length, n.z() / length);
  }
  return sum;
}

namespace {

// A face rotated to start at its smallest index: equal faces then compare equal.
Triangle canonical(Triangle t) {
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

}  // namespace

bool sameFaces(const std::vector<Triangle>& a, const std::vector<uint32_t>& map, const std::vector<Triangle>& b) {
  if (a.size() != b.size()) return false;
  std::vector<Triangle> x, y;
  x.reserve(a.size());
  y.reserve(b.size());
  for (Triangle t : a) {
    if (!map.empty())
      for (uint32_t& v : t) {
        if (v >= map.size()) return false;
        v = map[v];
      }
    x.push_back(canonical(t));
  }
  for (const Triangle& t : b) y.push_back(canonical(t));
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  return x == y;
}

}  // namespace patchwave
