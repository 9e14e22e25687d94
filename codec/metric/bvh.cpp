#include "metric/bvh.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "metric/closest_point.h"

namespace patchwave::metric {

namespace {

constexpr uint32_t kLeafSize = 4;
constexpr int kBinCount = 16;
// Past this depth nodes split at the object median, which halves the count every level:
// the tree stays shallower than kStackSize however skewed the input is.
constexpr int kMaxSahDepth = 48;
constexpr int kStackSize = 128;

double halfSurfaceArea(const Vec3& min, const Vec3& max) {
  const Vec3 e = max - min;
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

}  // namespace

struct TriangleBvh::BuildItem {
  Vec3 min, max, centroid;
  uint32_t face;
};

TriangleBvh::TriangleBvh(const TriMesh& mesh) {
  const size_t n = mesh.triangles.size();
  std::vector<BuildItem> items(n);
  for (size_t f = 0; f < n; ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    items[f].min = a.cwiseMin(b).cwiseMin(c);
    items[f].max = a.cwiseMax(b).cwiseMax(c);
    items[f].centroid = (a + b + c) / 3.0;
    items[f].face = uint32_t(f);
  }
  if (n == 0) return;

  nodes_.reserve(2 * (n / kLeafSize) + 1);
  nodes_.emplace_back();
  build(0, items, 0, uint32_t(n), 0);
  assert(depth_ + 2 < kStackSize);

  corners_.resize(n);
  faceOfSlot_.resize(n);
  slotOfFace_.resize(n);
  for (size_t slot = 0; slot < n; ++slot) {
    const uint32_t f = items[slot].face;
    const Triangle& t = mesh.triangles[f];
    corners_[slot] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
    faceOfSlot_[slot] = f;
    slotOfFace_[f] = uint32_t(slot);
  }
}

void TriangleBvh::build(uint32_t nodeIndex, std::vector<BuildItem>& items, uint32_t begin, uint32_t end, int depth) {
  depth_ = std::max(depth_, depth);
  Box3 bounds, centroids;
  for (uint32_t i = begin; i < end; ++i) {
    bounds.extend(items[i].min);
    bounds.extend(items[i].max);
    centroids.extend(items[i].centroid);
  }
  nodes_[nodeIndex].min = bounds.min;
  nodes_[nodeIndex].max = bounds.max;
  const uint32_t count = end - begin;
  if (count <= kLeafSize) {
    nodes_[nodeIndex].first = begin;
    nodes_[nodeIndex].count = count;
    return;
  }

  // Binned SAH: centroids fall into kBinCount slabs per axis and every slab boundary is
  // costed as (triangles left x area left) + (triangles right x area right).
  uint32_t mid = begin;
  if (depth < kMaxSahDepth) {
    double bestCost = std::numeric_limits<double>::infinity();
    int bestAxis = -1, bestSplit = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const double extent = centroids.max[axis] - centroids.min[axis];
      if (!(extent > 0)) continue;
      const double scale = kBinCount / extent;
      Box3 binBox[kBinCount];
      uint32_t binCount[kBinCount] = {};
      for (uint32_t i = begin; i < end; ++i) {
        const int bin = std::min(kBinCount - 1, int((items[i].centroid[axis] - centroids.min[axis]) * scale));
        ++binCount[bin];
        binBox[bin].extend(items[i].min);
        binBox[bin].extend(items[i].max);
      }
      // rightCost[s]: cost of bins [s, kBinCount), swept from the right.
      double rightCost[kBinCount] = {};
      Box3 sweep;
      uint32_t sweepCount = 0;
      for (int s = kBinCount - 1; s > 0; --s) {
        sweepCount += binCount[s];
        if (binCount[s]) sweep.extend(binBox[s].min), sweep.extend(binBox[s].max);
        rightCost[s] = sweepCount ? sweepCount * halfSurfaceArea(sweep.min, sweep.max) : -1;
      }
      sweep = Box3();
      sweepCount = 0;
      for (int s = 1; s < kBinCount; ++s) {
        sweepCount += binCount[s - 1];
        if (binCount[s - 1]) sweep.extend(binBox[s - 1].min), sweep.extend(binBox[s - 1].max);
        if (sweepCount == 0 || rightCost[s] < 0) continue;  // one side would be empty
        const double cost = sweepCount * halfSurfaceArea(sweep.min, sweep.max) + rightCost[s];
        if (cost < bestCost) bestCost = cost, bestAxis = axis, bestSplit = s;
      }
    }
    if (bestAxis >= 0) {
      const double lo = centroids.min[bestAxis];
      const double scale = kBinCount / (centroids.max[bestAxis] - lo);
      auto isLeft = [&](const BuildItem& item) {
        return std::min(kBinCount - 1, int((item.centroid[bestAxis] - lo) * scale)) < bestSplit;
      };
      mid = uint32_t(std::partition(items.begin() + begin, items.begin() + end, isLeft) - items.begin());
    }
  }
  if (mid == begin || mid == end) {
    // Object median along the widest centroid extent; equal centroids split by position
    // in the array, which still halves the node.
    const Vec3 extent = centroids.max - centroids.min;
    int axis = 0;
    if (extent[1] > extent[axis]) axis = 1;
    if (extent[2] > extent[axis]) axis = 2;
    mid = begin + count / 2;
    std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                     [axis](const BuildItem& x, const BuildItem& y) { return x.centroid[axis] < y.centroid[axis]; });
  }

  const uint32_t children = uint32_t(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[nodeIndex].first = children;
  nodes_[nodeIndex].count = 0;
  build(children, items, begin, mid, depth + 1);
  build(children + 1, items, mid, end, depth + 1);
}

namespace {

// Squared distance from p to an axis-aligned box (0 inside): a lower bound on the
// distance to anything the box holds.
template <class NodeT>
inline double boxSquaredDistance(const NodeT& node, const Vec3& p) {
  double sum = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = std::max(std::max(node.min[i] - p[i], p[i] - node.max[i]), 0.0);
    sum += d * d;
  }
  return sum;
}

}  // namespace

NearestHit TriangleBvh::nearest(const Vec3& p, uint32_t hintFace) const {
  NearestHit best;
  if (nodes_.empty()) return best;

  uint32_t hintSlot = kNone;
  if (hintFace < slotOfFace_.size()) {
    hintSlot = slotOfFace_[hintFace];
    const auto& t = corners_[hintSlot];
    best.point = closestPointOnTriangle(p, t[0], t[1], t[2]);
    best.squaredDistance = (best.point - p).squaredNorm();
    best.face = hintFace;
  }

  // Depth-first, nearer child first, each pending node kept with its box distance so
  // that it is skipped once a closer triangle has been found.
  struct Pending {
    uint32_t node;
    double squaredDistance;
  };
  Pending stack[kStackSize];
  int top = 0;
  const double rootDistance = boxSquaredDistance(nodes_[0], p);
  if (rootDistance < best.squaredDistance) stack[top++] = {0, rootDistance};

  while (top > 0) {
    const Pending pending = stack[--top];
    if (pending.squaredDistance >= best.squaredDistance) continue;
    const Node& node = nodes_[pending.node];
    if (node.count > 0) {
      for (uint32_t slot = node.first; slot < node.first + node.count; ++slot) {
        if (slot == hintSlot) continue;
        const auto& t = corners_[slot];
        const Vec3 q = closestPointOnTriangle(p, t[0], t[1], t[2]);
        const double d = (q - p).squaredNorm();
        if (d < best.squaredDistance) {
          best.squaredDistance = d;
          best.point = q;
          best.face = faceOfSlot_[slot];
        }
      }
      continue;
    }
    const uint32_t left = node.first, right = node.first + 1;
    const double leftDistance = boxSquaredDistance(nodes_[left], p);
    const double rightDistance = boxSquaredDistance(nodes_[right], p);
    // Push the farther child first so that the nearer one is searched first.
    const bool leftFirst = leftDistance <= rightDistance;
    const Pending near = leftFirst ? Pending{left, leftDistance} : Pending{right, rightDistance};
    const Pending far = leftFirst ? Pending{right, rightDistance} : Pending{left, leftDistance};
    if (far.squaredDistance < best.squaredDistance) stack[top++] = far;
    if (near.squaredDistance < best.squaredDistance) stack[top++] = near;
  }
  return best;
}

namespace {

// The t interval of the line inside a box, clipped to [lo, hi]; false when empty.
template <class NodeT>
inline bool lineBoxInterval(const NodeT& node, const Vec3& o, const Vec3& inv, double lo, double hi, double* t0,
                            double* t1) {
  for (int i = 0; i < 3; ++i) {
    double a = (node.min[i] - o[i]) * inv[i];
    double b = (node.max[i] - o[i]) * inv[i];
    if (a > b) std::swap(a, b);
    // NaN (0 * inf: the line lies in a slab face) keeps the other bounds.
    if (a > lo) lo = a;
    if (b < hi) hi = b;
  }
  *t0 = lo;
  *t1 = hi;
  return lo <= hi;
}

// Smallest |t| in [t0, t1].
inline double smallestMagnitude(double t0, double t1) {
  if (t0 <= 0 && t1 >= 0) return 0;
  return t0 > 0 ? t0 : -t1;
}

// Moller-Trumbore without culling: the line parameter of the crossing, or NaN.
inline double lineTriangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 p = d.cross(e2);
  const double det = e1.dot(p);
  const double scale = e1.squaredNorm() * e2.squaredNorm() * d.squaredNorm();
  if (!(det * det > 1e-24 * scale)) return std::numeric_limits<double>::quiet_NaN();
  const double inv = 1.0 / det;
  const Vec3 s = o - a;
  const double u = s.dot(p) * inv;
  const double eps = 1e-12;
  if (u < -eps || u > 1 + eps) return std::numeric_limits<double>::quiet_NaN();
  const Vec3 q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < -eps || u + v > 1 + eps) return std::numeric_limits<double>::quiet_NaN();
  return e2.dot(q) * inv;
}

}  // namespace

RayHit TriangleBvh::nearestAlongLine(const Vec3& origin, const Vec3& direction, double tMin, double tMax) const {
  RayHit best;
  if (nodes_.empty() || !(tMin <= tMax)) return best;
  const Vec3 inv(1.0 / direction.x(), 1.0 / direction.y(), 1.0 / direction.z());
  struct Pending {
    uint32_t node;
    double bound;  // smallest |t| the node can hold
  };
  Pending stack[kStackSize];
  int top = 0;
  double t0, t1;
  if (lineBoxInterval(nodes_[0], origin, inv, tMin, tMax, &t0, &t1)) stack[top++] = {0, smallestMagnitude(t0, t1)};
  double bestAbs = std::numeric_limits<double>::infinity();
  while (top > 0) {
    const Pending pending = stack[--top];
    if (pending.bound >= bestAbs) continue;
    const Node& node = nodes_[pending.node];
    if (node.count > 0) {
      for (uint32_t slot = node.first; slot < node.first + node.count; ++slot) {
        const auto& t = corners_[slot];
        const double hit = lineTriangle(origin, direction, t[0], t[1], t[2]);
        if (!(hit >= tMin && hit <= tMax)) continue;
        if (std::abs(hit) < bestAbs) {
          bestAbs = std::abs(hit);
          best.t = hit;
          best.face = faceOfSlot_[slot];
        }
      }
      continue;
    }
    Pending children[2];
    int n = 0;
    for (uint32_t child = node.first; child < node.first + 2; ++child) {
      if (lineBoxInterval(nodes_[child], origin, inv, tMin, tMax, &t0, &t1)) {
        const double bound = smallestMagnitude(t0, t1);
        if (bound < bestAbs) children[n++] = {child, bound};
      }
    }
    if (n == 2 && children[0].bound < children[1].bound) std::swap(children[0], children[1]);
    for (int i = 0; i < n; ++i) stack[top++] = children[i];
  }
  return best;
}

}  // namespace patchwave::metric
