#include "patchwave/mesh.h"

#include <algorithm>

namespace patchwave {

Box3 boundingBox(const std::vector<Vec3>& positions) {
  Box3 box;
  for (const Vec3& p : positions) box.extend(p);
  return box;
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
