// Bounding volume hierarchy over the triangles of a mesh, for nearest-point queries.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "patchwave/mesh.h"

namespace patchwave::metric {

struct NearestHit {
  double squaredDistance = std::numeric_limits<double>::infinity();
  uint32_t face = ~0u;  // index into the mesh's triangles; ~0u when nothing was found
  Vec3 point = Vec3::Zero();
};

// A ray's crossing of the surface: origin + t * direction lies on `face`.
struct RayHit {
  double t = std::numeric_limits<double>::infinity();
  uint32_t face = ~0u;  // ~0u when nothing was found
};

// Binned-SAH BVH with its nodes in one flat array, children of a node side by side, and
// the triangle corners copied in leaf order so that a leaf reads contiguous memory.
// Immutable after construction, so any number of threads may query it at once.
class TriangleBvh {
 public:
  // Every face index of `mesh` must be a valid vertex index (callers validate first).
  explicit TriangleBvh(const TriMesh& mesh);

  // The surface point nearest to p. `hintFace` is a face believed to be close, typically
  // the answer for a neighbouring query: its distance seeds the pruning bound, which
  // makes the search cheap when queries come in spatially coherent order. The hint
  // changes the time taken, and between faces at equal distance which one is reported,
  // but not the distance beyond rounding.
  NearestHit nearest(const Vec3& p, uint32_t hintFace = kNone) const;

  // The crossing of the line origin + t * direction, t in [tMin, tMax] (tMin may be
  // negative: both ways along the line), with the smallest |t|. Triangles are hit from
  // either side; `direction` need not be unit (t is in its units).
  RayHit nearestAlongLine(const Vec3& origin, const Vec3& direction, double tMin, double tMax) const;

  size_t faceCount() const { return faceOfSlot_.size(); }
  size_t nodeCount() const { return nodes_.size(); }
  int depth() const { return depth_; }

 private:
  // A leaf when count > 0: triangles [first, first + count) of the slot arrays.
  // Otherwise the children are nodes first and first + 1.
  struct Node {
    Vec3 min, max;
    uint32_t first = 0;
    uint32_t count = 0;
  };
  struct BuildItem;

  void build(uint32_t nodeIndex, std::vector<BuildItem>& items, uint32_t begin, uint32_t end, int depth);

  std::vector<Node> nodes_;
  std::vector<std::array<Vec3, 3>> corners_;  // by slot (leaf order)
  std::vector<uint32_t> faceOfSlot_;
  std::vector<uint32_t> slotOfFace_;
  int depth_ = 0;
};

}  // namespace patchwave::metric
