// Unfolding a level of the resampled mesh by the very test RemeshReport::flippedVsInput
// counts (facingInput): unfoldLevel moves vertices one at a time, unfoldCorners a flipped
// face's corners together (remesh_internal.h). Both aim through a one-ring's shape.
#include <algorithm>
#include <cmath>

#include "hierarchy/hierarchy.h"
#include "metric/bvh.h"
#include "remesh/remesh_internal.h"

namespace patchwave::remeshing {

namespace {
// Rounds of unfolding per level: each moves only vertices whose ring gets fewer flips.
constexpr int kUnfoldRounds = 8;
// Facing tests a level's unfolding may make, per face of the level, beyond finding the
// suspects (the horse's levels take 1 to 2).
constexpr size_t kUnfoldTestsPerFace = 8;
// The same for unfoldCorners, beyond the scan for flipped faces.
constexpr size_t kCornerTestsPerFace = 8;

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

Vec3 InputSurface::normalAt(uint32_t f, const Vec3& p) const { return smoothNormalAt(mesh, cornerNormal, f, p); }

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

namespace {

// What both unfolding passes work on: the input, the positions they move, and the BVH
// hint their queries share (the face found last, near the next query).
struct Unfolding {
  const InputSurface& input;
  std::vector<Vec3>& positions;
  std::vector<Vec3>& surfaceNormal;
  uint32_t hint = kNone;
  size_t queries = 0;  // facing tests made

  Unfolding(const InputSurface& surface, std::vector<Vec3>* remeshed, std::vector<Vec3>* normals)
      : input(surface), positions(*remeshed), surfaceNormal(*normals) {}

  // facingInput, the test the report counts flips with.
  double facing(const Vec3& a, const Vec3& b, const Vec3& c) {
    ++queries;
    return facingInput(input.bvh, input.mesh, input.cornerNormal, a, b, c, &hint);
  }
  bool flipped(uint32_t a, uint32_t b, uint32_t c) { return facing(positions[a], positions[b], positions[c]) < 0; }
};

// One vertex of unfoldLevel looking for the place where fewest faces of its one-ring are
// flipped: where it starts, and the best place tried so far.
struct VertexSearch {
  Unfolding& u;
  const bool finest;  // of the hierarchy: no children inherit a flip
  const uint32_t v;
  const uint32_t* ring;
  const size_t valence;
  // Of the last count: how far the flipped faces are turned (sum of -cos over them) and
  // the smallest angle around v.
  double depth = 0, smallest = 180;
  int before = 0;
  double depthBefore = 0, angleFloor = 0;
  Vec3 start, startNormal, step;  // step: towards the ring's centroid, tangential
  RingShape shape;
  int best = 0;
  double bestDepth = 0;
  Vec3 bestPosition, bestNormal;
  bool bestOnSurface = true;

  VertexSearch(Unfolding& unfolding, bool atFinest, uint32_t vertex, const uint32_t* ringVertices, size_t count)
      : u(unfolding), finest(atFinest), v(vertex), ring(ringVertices), valence(count) {}

  // Flipped faces around v where it is now; sets depth and smallest.
  int flippedAround() {
    int n = 0;
    depth = 0;
    smallest = 180;
    for (size_t i = 0; i < valence; ++i) {
      const Vec3 &a = u.positions[v], &b = u.positions[ring[i]], &c = u.positions[ring[(i + 1) % valence]];
      smallest = std::min(smallest, smallestAngle(a, b, c));
      const double f = u.facing(a, b, c);
      if (!(f < 0)) continue;
      ++n;
      depth -= f / std::max((b - a).cross(c - a).norm(), 1e-300);
    }
    return n;
  }

  // Where v starts; false if nothing around it is flipped.
  bool begin() {
    before = flippedAround();
    if (before == 0) return false;
    depthBefore = depth;
    // No unfolding by a near-degenerate face: the angles may not fall below this.
    angleFloor = std::min(smallest, kUnfoldMinDegrees);
    start = u.positions[v];
    startNormal = u.surfaceNormal[v];
    shape = ringShape(u.positions, ring, valence);
    step = shape.centroid - start;
    step -= step.dot(startNormal) * startNormal;
    best = before;
    bestDepth = depthBefore;
    bestPosition = start;
    bestNormal = startNormal;
    return true;
  }

  // At the finest level (no children inherit it) a move on the input that only turns the
  // flipped faces less is progress too: it lowers the level's total turn without adding
  // a flip. Rounds are bounded anyway.
  void tryAt(const Vec3& x, bool onSurface) {
    u.positions[v] = x;
    const int n = flippedAround();
    if (smallest < angleFloor) return;
    if (n < best || (finest && onSurface && n == best && depth < bestDepth - 1e-9)) {
      bestDepth = depth;
      const metric::NearestHit near = u.input.bvh.nearest(x, u.hint);
      best = n;
      bestPosition = x;
      bestNormal = near.face != kNone ? u.input.normalAt(near.face, near.point) : startNormal;
      bestOnSurface = onSurface;
    }
  }

  // Targets onto the input: all pierced first, along the way the ring itself faces onto a
  // sheet facing that way (on a thin wall the nearest point may lie on the other side),
  // then all at their nearest point.
  void tryOnInput(const std::vector<Vec3>& targets) {
    for (const Vec3& target : targets) {
      if (best == 0) return;
      Vec3 x;
      if (shape.pierces() && u.input.orientedPierce(target, shape.facing, shape.reach, &x)) tryAt(x, true);
    }
    for (const Vec3& target : targets) {
      if (best == 0) return;
      const metric::NearestHit near = u.input.bvh.nearest(target, u.hint);
      if (near.face != kNone) tryAt(near.point, true);
    }
  }

  // Halfway from the ring's centroid to each ring vertex and to each ring edge's midpoint.
  std::vector<Vec3> insideRing() const {
    std::vector<Vec3> wide;
    for (size_t i = 0; i < valence; ++i) {
      wide.push_back(0.5 * (shape.centroid + u.positions[ring[i]]));
      wide.push_back(0.5 * shape.centroid + 0.25 * (u.positions[ring[i]] + u.positions[ring[(i + 1) % valence]]));
    }
    return wide;
  }

  // On the input: the smallest tangential move first, then the ring's centroid; then a
  // wider search over the ring's inside; last resort, off the input, the relaxed
  // positions themselves.
  void search() {
    const Vec3& centroid = shape.centroid;
    tryOnInput({start + 0.25 * step, start + 0.5 * step, start + step, centroid});
    std::vector<Vec3> wide;
    if (best > 0) {
      wide = insideRing();
      tryOnInput(wide);
    }
    for (const Vec3& target : {Vec3(start + 0.5 * step), Vec3(start + step), centroid}) {
      if (best == 0) break;
      tryAt(target, false);
    }
    for (const Vec3& target : wide) {
      if (best == 0) break;
      tryAt(target, false);
    }
  }
};

// One call of unfoldLevel: the level and what on it may move.
struct LevelUnfolding : Unfolding {
  const Hierarchy& h;
  const int fine;
  const uint32_t firstMovable;
  const std::vector<int>& loopOf;
  const std::function<void(uint32_t, bool)>& moved;
  bool skipped = false;  // a suspect that may not move

  LevelUnfolding(const InputSurface& surface, const Hierarchy& hierarchy, int level, uint32_t movableFrom,
                 const std::vector<int>& boundaryLoop, std::vector<Vec3>* remeshed, std::vector<Vec3>* normals,
                 const std::function<void(uint32_t, bool)>& onMove)
      : Unfolding(surface, remeshed, normals),
        h(hierarchy),
        fine(level),
        firstMovable(movableFrom),
        loopOf(boundaryLoop),
        moved(onMove) {}

  // The movable corners of flipped faces.
  std::vector<uint32_t> suspects() {
    std::vector<uint32_t> found;
    for (const Triangle& c : h.faces(fine)) {
      if (!flipped(c[0], c[1], c[2])) continue;
      const size_t before = found.size();
      for (uint32_t v : c)
        if (v >= firstMovable) found.push_back(v);
      skipped = skipped || found.size() == before;  // a flipped face nothing here may move
    }
    return found;
  }

  // Moves v to its best place; where faces around it stay flipped, v and the movable
  // corners of those faces go to `next` (its neighbours may unfold what it cannot).
  void unfoldVertex(uint32_t v, std::vector<uint32_t>* next) {
    uint32_t ring[kMaxRing];
    bool onBoundary = false;
    const size_t valence = h.oneRing(fine, v, ring, kMaxRing, &onBoundary);
    // Boundary vertices stay on their curve.
    if (loopOf[v] >= 0 || onBoundary || valence < 3 || valence > kMaxRing) {
      skipped = true;
      return;
    }
    VertexSearch s(*this, fine == h.levels(), v, ring, valence);
    if (!s.begin()) return;
    s.search();
    positions[v] = s.bestPosition;
    surfaceNormal[v] = s.bestNormal;
    if (s.best < s.before || s.bestDepth < s.depthBefore) moved(v, s.bestOnSurface);
    if (s.best == 0) return;
    next->push_back(v);
    for (size_t i = 0; i < valence; ++i) {
      const uint32_t r0 = ring[i], r1 = ring[(i + 1) % valence];
      if (!flipped(v, r0, r1)) continue;
      if (r0 >= firstMovable) next->push_back(r0);
      if (r1 >= firstMovable) next->push_back(r1);
    }
  }
};

// One flipped face of unfoldCorners: its movable corners, the places each may take
// (the first where it is) and the faces around them.
struct CornerUnfolding : Unfolding {
  const Hierarchy& h;
  const uint32_t firstMovable;
  const std::vector<int>& loopOf;
  std::vector<uint32_t> corners;
  std::vector<std::vector<Vec3>> places;
  std::vector<Triangle> around;  // each once, its smallest vertex first

  CornerUnfolding(const InputSurface& surface, const Hierarchy& hierarchy, uint32_t movableFrom,
                  const std::vector<int>& boundaryLoop, std::vector<Vec3>* remeshed, std::vector<Vec3>* normals)
      : Unfolding(surface, remeshed, normals), h(hierarchy), firstMovable(movableFrom), loopOf(boundaryLoop) {}

  // Where corner v may go: where it is; halfway to its ring's centroid and there, pierced
  // along the ring's facing or nearest; small steps towards each ring vertex, which turn
  // it about its neighbours, onto the input.
  std::vector<Vec3> placesOf(uint32_t v, const uint32_t* ring, size_t valence) {
    const RingShape shape = ringShape(positions, ring, valence);
    std::vector<Vec3> o{positions[v]};
    for (const Vec3& target : {Vec3(0.5 * (positions[v] + shape.centroid)), shape.centroid}) {
      Vec3 x;
      if (shape.pierces() && input.orientedPierce(target, shape.facing, shape.reach, &x)) o.push_back(x);
      const metric::NearestHit near = input.bvh.nearest(target, hint);
      if (near.face != kNone) o.push_back(near.point);
    }
    for (size_t i = 0; i < valence; ++i) {
      const metric::NearestHit near = input.bvh.nearest(positions[v] + 0.2 * (positions[ring[i]] - positions[v]), hint);
      if (near.face != kNone) o.push_back(near.point);
    }
    return o;
  }

  // The corners of `face` that may move (not base, not on a boundary curve or ring).
  void gather(const Triangle& face) {
    corners.clear();
    places.clear();
    around.clear();
    for (uint32_t v : face) {
      if (v < firstMovable || loopOf[v] >= 0) continue;
      uint32_t ring[kMaxRing];
      bool onBoundary = false;
      const size_t valence = h.oneRing(h.levels(), v, ring, kMaxRing, &onBoundary);
      if (onBoundary || valence < 3 || valence > kMaxRing) continue;
      corners.push_back(v);
      for (size_t i = 0; i < valence; ++i) {
        Triangle t{v, ring[i], ring[(i + 1) % valence]};
        while (t[0] > t[1] || t[0] > t[2]) t = Triangle{t[1], t[2], t[0]};
        around.push_back(t);
      }
      places.push_back(placesOf(v, ring, valence));
    }
    sortUnique(&around);
  }

  int flippedAround(double* smallest) {
    int n = 0;
    *smallest = 180;
    for (const Triangle& t : around) {
      n += flipped(t[0], t[1], t[2]);
      *smallest = std::min(*smallest, smallestAngle(positions[t[0]], positions[t[1]], positions[t[2]]));
    }
    return n;
  }

  // Of every combination of places, the first with fewest flipped faces around, no angle
  // below kUnfoldMinDegrees (or the smallest before).
  std::vector<size_t> bestChoice() {
    double smallest = 0;
    int best = flippedAround(&smallest);
    const double floor = std::min(smallest, kUnfoldMinDegrees);
    std::vector<size_t> choice(corners.size(), 0), bestChoice = choice;
    for (;;) {  // every combination, as a mixed-radix counter
      size_t k = 0;
      while (k < corners.size() && ++choice[k] == places[k].size()) choice[k++] = 0;
      if (k == corners.size()) break;
      for (size_t i = 0; i < corners.size(); ++i) positions[corners[i]] = places[i][choice[i]];
      const int n = flippedAround(&smallest);
      if (n < best && smallest >= floor) {
        best = n;
        bestChoice = choice;
        if (best == 0) break;  // no later combination can do better
      }
    }
    return bestChoice;
  }

  void moveTo(const std::vector<size_t>& choice, const std::function<void(uint32_t)>& moved) {
    for (size_t i = 0; i < corners.size(); ++i) {
      const uint32_t v = corners[i];
      positions[v] = places[i][choice[i]];
      if (choice[i] == 0) continue;
      const metric::NearestHit near = input.bvh.nearest(positions[v], hint);
      if (near.face != kNone) surfaceNormal[v] = input.normalAt(near.face, near.point);
      moved(v);  // every place but the first lies on the input
    }
  }
};

}  // namespace

bool unfoldLevel(const InputSurface& input, const Hierarchy& h, int fine, uint32_t firstMovable,
                 const std::vector<int>& loopOf, std::vector<Vec3>* positions, std::vector<Vec3>* surfaceNormal,
                 const std::function<void(uint32_t, bool)>& moved, const FractionSink& progress) {
  LevelUnfolding level(input, h, fine, firstMovable, loopOf, positions, surfaceNormal, moved);
  std::vector<uint32_t> suspects = level.suspects();
  // A noisy input's normals make flips of half its faces, each suspect searched again and
  // again: the work stops at a budget linear in the level's faces (a 0.05 % noisy
  // million-face sphere otherwise sat here for over 7 minutes).
  const size_t budget = kUnfoldTestsPerFace * size_t(h.faceCount(fine)) + level.queries;
  for (int round = 0; round < kUnfoldRounds && !suspects.empty() && level.queries < budget; ++round) {
    sortUnique(&suspects);
    std::vector<uint32_t> next;
    for (size_t i = 0; i < suspects.size(); ++i) {
      if (level.queries >= budget) {
        next.insert(next.end(), suspects.begin() + ptrdiff_t(i), suspects.end());
        break;
      }
      if (progress) progress((round + double(i) / double(suspects.size())) / kUnfoldRounds);
      level.unfoldVertex(suspects[i], &next);
    }
    suspects = std::move(next);
  }
  return suspects.empty() && !level.skipped;
}

void unfoldCorners(const InputSurface& input, const Hierarchy& h, uint32_t firstMovable, const std::vector<int>& loopOf,
                   std::vector<Vec3>* positions, std::vector<Vec3>* surfaceNormal,
                   const std::function<void(uint32_t)>& moved) {
  CornerUnfolding face(input, h, firstMovable, loopOf, positions, surfaceNormal);
  // Each flipped face tries every combination of its corners' places (about a thousand,
  // each tested on the faces around): a noisy input's many flips are stopped at a budget
  // linear in the faces, as unfoldLevel's (the horse, bunny and venus take 1.2 to 3
  // tests a face, the scan included; a 0.05 % noisy million-face sphere sat here for
  // minutes).
  const size_t budget = (1 + kCornerTestsPerFace) * size_t(h.faceCount(h.levels()));
  for (const Triangle& t : h.faces(h.levels())) {
    if (face.queries >= budget) break;
    if (!face.flipped(t[0], t[1], t[2])) continue;
    face.gather(t);
    if (face.corners.size() < 2) continue;
    face.moveTo(face.bestChoice(), moved);
  }
}

}  // namespace patchwave::remeshing
