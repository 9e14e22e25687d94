// Unfolding a level of the resampled mesh by the very test RemeshReport::flippedVsInput
// counts (facingInput): unfoldLevel moves vertices one at a time, unfoldCorners a flipped
// face's corners together (remesh_internal.h). Both aim through a one-ring's shape.
#include <algorithm>
#include <cmath>

#include "metric/bvh.h"
#include "hierarchy/hierarchy.h"
#include "remesh/remesh_internal.h"

namespace patchwave::remeshing {

namespace {
// Rounds of unfolding per level: each moves only vertices whose ring gets fewer flips.
constexpr int kUnfoldRounds = 8;

// A one-ring's centroid, the unit normal the ring faces (zero if it faces no way) and its
// reach (the farthest ring vertex from the centroid): where and how far to pierce.
struct RingShape {
  Vec3 centroid = Vec3::Zero(), facing = Vec3::Zero();
  double reach = 0;
  bool faces = false;  // the facing has a direction
  bool pierces() const { return faces && reach > 0; }
};
RingShape ringShape(const std::vector<Vec3>& positions, const uint32_t* ring, size_t valence) {
  RingShape r;
  for (size_t i = 0; i < valence; ++i) r.centroid += positions[ring[i]];
  r.centroid /= double(valence);
  for (size_t i = 0; i < valence; ++i) {
    r.facing += positions[ring[i]].cross(positions[ring[(i + 1) % valence]]);
    r.reach = std::max(r.reach, (positions[ring[i]] - r.centroid).norm());
  }
  const double length = r.facing.norm();
  r.faces = length > 0;
  if (r.faces) r.facing /= length;
  return r;
}
}  // namespace

Vec3 InputSurface::normalAt(uint32_t f, const Vec3& p) const { return smoothNormalAt(mesh, vertexNormal, f, p); }

bool InputSurface::orientedPierce(const Vec3& x, const Vec3& n, double reach, Vec3* out) const {
  bool found = false;
  double bestT = reach;
  for (double side : {1.0, -1.0}) {
    const Vec3 d = side * n;
    double from = 0;
    for (int k = 0; k < 8 && from <= bestT; ++k) {  // past at most a few wrong-facing sheets
      const metric::RayHit hit = bvh.nearestAlongLine(x, d, from, bestT);
      if (hit.face == metric::RayHit().face) break;
      if (faceNormal[hit.face].dot(n) > 0) {
        found = true;
        bestT = hit.t;
        *out = x + hit.t * d;
        break;
      }
      from = hit.t + 1e-9 * reach;
    }
  }
  return found;
}

bool unfoldLevel(const InputSurface& input, const Hierarchy& h, int fine, uint32_t firstMovable,
                 const std::vector<int>& loopOf, std::vector<Vec3>* positionsOut, std::vector<Vec3>* surfaceNormalOut,
                 const std::function<void(uint32_t, bool)>& moved) {
  const metric::TriangleBvh& bvh = input.bvh;
  const TriMesh& mesh = input.mesh;
  const std::vector<Vec3>& vertexNormal = input.vertexNormal;
  std::vector<Vec3>& positions = *positionsOut;
  std::vector<Vec3>& surfaceNormal = *surfaceNormalOut;
  bool skipped = false;  // a suspect that may not move
  uint32_t hint = metric::TriangleBvh::kNoFace;
  const bool finest = fine == h.levels();
  auto flipped = [&](uint32_t a, uint32_t b, uint32_t c) {
    return facingInput(bvh, mesh, vertexNormal, positions[a], positions[b], positions[c], &hint) < 0;
  };
  std::vector<uint32_t> suspects;  // movable vertices of flipped faces
  for (const Triangle& c : h.faces(fine)) {
    if (!flipped(c[0], c[1], c[2])) continue;
    const size_t before = suspects.size();
    for (uint32_t v : c)
      if (v >= firstMovable) suspects.push_back(v);
    skipped = skipped || suspects.size() == before;  // a flipped face nothing here may move
  }
  for (int round = 0; round < kUnfoldRounds && !suspects.empty(); ++round) {
    std::sort(suspects.begin(), suspects.end());
    suspects.erase(std::unique(suspects.begin(), suspects.end()), suspects.end());
    std::vector<uint32_t> next;
    for (uint32_t odd : suspects) {
      uint32_t ring[64];
      bool onBoundary = false;
      const size_t valence = h.oneRing(fine, odd, ring, 64, &onBoundary);
      // Boundary vertices stay on their curve.
      if (loopOf[odd] >= 0 || onBoundary || valence < 3 || valence > 64) {
        skipped = true;
        continue;
      }
      // Flipped faces around it, how far they are turned (sum of -cos over them) and
      // the smallest angle.
      double depth = 0, smallest = 180;
      auto flippedAround = [&]() {
        int n = 0;
        depth = 0;
        smallest = 180;
        for (size_t i = 0; i < valence; ++i) {
          const Vec3 &a = positions[odd], &b = positions[ring[i]], &c = positions[ring[(i + 1) % valence]];
          smallest = std::min(smallest, smallestAngle(a, b, c));
          const double f = facingInput(bvh, mesh, vertexNormal, a, b, c, &hint);
          if (!(f < 0)) continue;
          ++n;
          depth -= f / std::max((b - a).cross(c - a).norm(), 1e-300);
        }
        return n;
      };
      const int before = flippedAround();
      if (before == 0) continue;
      const double depthBefore = depth;
      // No unfolding by a near-degenerate face: the angles may not fall below this.
      const double angleFloor = std::min(smallest, kUnfoldMinDegrees);
      const Vec3 start = positions[odd], startNormal = surfaceNormal[odd];
      const RingShape shape = ringShape(positions, ring, valence);
      const Vec3& centroid = shape.centroid;
      Vec3 step = centroid - start;
      step -= step.dot(startNormal) * startNormal;
      int best = before;
      double bestDepth = depthBefore;
      Vec3 bestPosition = start, bestNormal = startNormal;
      bool bestOnSurface = true;
      // At the finest level (no children inherit it) a move on the input that only
      // turns the flipped faces less is progress too: it lowers the level's total turn
      // without adding a flip. Rounds are bounded anyway.
      auto tryAt = [&](const Vec3& x, bool onSurface) {
        positions[odd] = x;
        const int n = flippedAround();
        if (smallest < angleFloor) return;
        if (n < best || (finest && onSurface && n == best && depth < bestDepth - 1e-9)) {
          bestDepth = depth;
          const metric::NearestHit near = bvh.nearest(x, hint);
          best = n;
          bestPosition = x;
          bestNormal = near.face != metric::TriangleBvh::kNoFace ? input.normalAt(near.face, near.point) : startNormal;
          bestOnSurface = onSurface;
        }
      };
      // On the input: the smallest tangential move first, then the ring's centroid;
      // each pierced along the way the ring itself faces onto a sheet facing that way
      // (on a thin wall the nearest point may lie on the other side), then the nearest.
      // Targets onto the input: all pierced first, then all at their nearest point.
      auto tryOnInput = [&](const std::vector<Vec3>& targets) {
        for (const Vec3& target : targets) {
          if (best == 0) return;
          Vec3 x;
          if (shape.pierces() && input.orientedPierce(target, shape.facing, shape.reach, &x)) tryAt(x, true);
        }
        for (const Vec3& target : targets) {
          if (best == 0) return;
          const metric::NearestHit near = bvh.nearest(target, hint);
          if (near.face != metric::TriangleBvh::kNoFace) tryAt(near.point, true);
        }
      };
      tryOnInput({start + 0.25 * step, start + 0.5 * step, start + step, centroid});
      // Then a wider search over the ring's inside: halfway from its centroid to each
      // ring vertex and to each ring edge's midpoint, pierced, nearest, then as they are.
      std::vector<Vec3> wide;
      if (best > 0) {
        for (size_t i = 0; i < valence; ++i) {
          wide.push_back(0.5 * (centroid + positions[ring[i]]));
          wide.push_back(0.5 * centroid + 0.25 * (positions[ring[i]] + positions[ring[(i + 1) % valence]]));
        }
        tryOnInput(wide);
      }
      // Last resort, off the input: the relaxed positions themselves.
      for (const Vec3& target : {Vec3(start + 0.5 * step), Vec3(start + step), centroid}) {
        if (best == 0) break;
        tryAt(target, false);
      }
      for (const Vec3& target : wide) {
        if (best == 0) break;
        tryAt(target, false);
      }
      positions[odd] = bestPosition;
      surfaceNormal[odd] = bestNormal;
      if (best < before || bestDepth < depthBefore) moved(odd, bestOnSurface);
      if (best == 0) continue;
      // Still flipped around it: its neighbours of this level may unfold what it cannot.
      next.push_back(odd);
      for (size_t i = 0; i < valence; ++i) {
        const uint32_t r0 = ring[i], r1 = ring[(i + 1) % valence];
        if (!flipped(odd, r0, r1)) continue;
        if (r0 >= firstMovable) next.push_back(r0);
        if (r1 >= firstMovable) next.push_back(r1);
      }
    }
    suspects = std::move(next);
  }
  return suspects.empty() && !skipped;
}

void unfoldCorners(const InputSurface& input, const Hierarchy& h, uint32_t firstMovable, const std::vector<int>& loopOf,
                   std::vector<Vec3>* positionsOut, std::vector<Vec3>* surfaceNormalOut,
                   const std::function<void(uint32_t)>& moved) {
  const metric::TriangleBvh& bvh = input.bvh;
  const TriMesh& mesh = input.mesh;
  const std::vector<Vec3>& vertexNormal = input.vertexNormal;
  std::vector<Vec3>& positions = *positionsOut;
  std::vector<Vec3>& surfaceNormal = *surfaceNormalOut;
  uint32_t hint = metric::TriangleBvh::kNoFace;
  auto flipped = [&](uint32_t a, uint32_t b, uint32_t c) {
    return facingInput(bvh, mesh, vertexNormal, positions[a], positions[b], positions[c], &hint) < 0;
  };
  const std::vector<Triangle>& finest = h.faces(h.levels());
  for (const Triangle& face : finest) {
    if (!flipped(face[0], face[1], face[2])) continue;
    std::vector<uint32_t> corners;
    std::vector<std::vector<Vec3>> options;
    std::vector<Triangle> around;
    for (uint32_t v : face) {
      if (v < firstMovable || loopOf[v] >= 0) continue;
      uint32_t ring[64];
      bool onBoundary = false;
      const size_t valence = h.oneRing(h.levels(), v, ring, 64, &onBoundary);
      if (onBoundary || valence < 3 || valence > 64) continue;
      corners.push_back(v);
      for (size_t i = 0; i < valence; ++i) {
        Triangle t{v, ring[i], ring[(i + 1) % valence]};
        while (t[0] > t[1] || t[0] > t[2]) t = Triangle{t[1], t[2], t[0]};
        around.push_back(t);
      }
      const RingShape shape = ringShape(positions, ring, valence);
      std::vector<Vec3> o{positions[v]};
      for (const Vec3& target : {Vec3(0.5 * (positions[v] + shape.centroid)), shape.centroid}) {
        Vec3 x;
        if (shape.pierces() && input.orientedPierce(target, shape.facing, shape.reach, &x)) o.push_back(x);
        const metric::NearestHit near = bvh.nearest(target, hint);
        if (near.face != metric::TriangleBvh::kNoFace) o.push_back(near.point);
      }
      // and small steps towards each ring vertex, which turn it about its neighbours
      for (size_t i = 0; i < valence; ++i) {
        const metric::NearestHit near = bvh.nearest(positions[v] + 0.2 * (positions[ring[i]] - positions[v]), hint);
        if (near.face != metric::TriangleBvh::kNoFace) o.push_back(near.point);
      }
      options.push_back(std::move(o));
    }
    if (corners.size() < 2) continue;
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    auto count = [&](double* smallest) {
      int n = 0;
      *smallest = 180;
      for (const Triangle& t : around) {
        n += flipped(t[0], t[1], t[2]);
        *smallest = std::min(*smallest, smallestAngle(positions[t[0]], positions[t[1]], positions[t[2]]));
      }
      return n;
    };
    double smallest = 0;
    const int before = count(&smallest);
    const double floor = std::min(smallest, kUnfoldMinDegrees);
    int best = before;
    std::vector<size_t> choice(corners.size(), 0), bestChoice = choice;
    for (;;) {  // every combination, as a mixed-radix counter
      size_t k = 0;
      while (k < corners.size() && ++choice[k] == options[k].size()) choice[k++] = 0;
      if (k == corners.size()) break;
      for (size_t i = 0; i < corners.size(); ++i) positions[corners[i]] = options[i][choice[i]];
      const int n = count(&smallest);
      if (n < best && smallest >= floor) {
        best = n;
        bestChoice = choice;
      }
    }
    for (size_t i = 0; i < corners.size(); ++i) {
      const uint32_t v = corners[i];
      positions[v] = options[i][bestChoice[i]];
      if (bestChoice[i] == 0) continue;
      const metric::NearestHit near = bvh.nearest(positions[v], hint);
      if (near.face != metric::TriangleBvh::kNoFace) surfaceNormal[v] = input.normalAt(near.face, near.point);
      moved(v);  // every option but the first lies on the input
    }
  }
}

}  // namespace patchwave::remeshing
