// Quadrisection of the base with every new vertex on the input surface, normal-first:
// the odd vertex of an interior edge is where the line through its Butterfly prediction
// along the decoder's frame normal (wavelet.h predict / localFrame, the exact values a
// decoder computes) meets the input nearest to the prediction, so its detail is almost
// one scalar. A missing or implausible crossing (farther than half the edge, or on a
// sheet facing the other way) falls back to the closest surface point to the
// prediction. Where a child face would turn against the input's (smoothed) normal at its
// corners, its odd vertices are first relaxed tangentially (towards their fine one-ring's
// centroid, back onto the surface), then put at the surface point closest to the edge
// midpoint, and only as a last resort at the midpoint itself.
// Boundary edges take the arc-length midpoint of the input boundary between their
// endpoints, so boundary loops stay on the input's boundary curves. Last, the odd vertices
// of slivers and of faces still folded are relaxed the same way, but only where that
// widens the smallest angle around them (or unfolds a face): most vertices keep their
// pierced, purely normal place. Finally each level is unfolded by the test the report
// counts flips with (facingInput): odd vertices of faces that face against the input
// under their centroid move towards their one-ring's centroid, on the input if that
// unfolds as much (pierced along the way the ring faces, onto a sheet facing that way,
// so that a thin wall's other side is skipped), else off it; once more on the finest
// mesh with every non-base vertex movable, and last the corners of a face still flipped
// move together.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "metric/bvh.h"
#include "hierarchy/hierarchy.h"
#include "wavelet/transform.h"
#include "remesh/remesh_internal.h"

namespace patchwave::remeshing {

namespace {

// The input's boundary loops as arc-length parametrised polylines.
struct BoundaryCurves {
  std::vector<int> loopOf;        // per input vertex, -1 inside
  std::vector<double> paramOf;    // per input vertex, arc length from its loop's start
  std::vector<std::vector<uint32_t>> loops;
  std::vector<std::vector<double>> arc;  // cumulative length at each loop vertex
  std::vector<double> length;

  explicit BoundaryCurves(const TriMesh& mesh) {
    const size_t n = mesh.positions.size();
    std::unordered_map<uint64_t, int> use;
    auto key = [](uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
    for (const Triangle& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) ++use[key(t[k], t[(k + 1) % 3])];
    std::vector<uint32_t> next(n, kNone);
    for (const Triangle& t : mesh.triangles)
      for (int k = 0; k < 3; ++k)
        if (use[key(t[k], t[(k + 1) % 3])] == 1) next[t[k]] = t[(k + 1) % 3];
    loopOf.assign(n, -1);
    paramOf.assign(n, 0);
    for (uint32_t v = 0; v < n; ++v) {
      if (next[v] == kNone || loopOf[v] >= 0) continue;
      const int id = int(loops.size());
      loops.emplace_back();
      arc.emplace_back();
      double s = 0;
      uint32_t w = v;
      while (w != kNone && loopOf[w] < 0) {
        loopOf[w] = id;
        paramOf[w] = s;
        loops.back().push_back(w);
        arc.back().push_back(s);
        const uint32_t x = next[w];
        if (x != kNone) s += (mesh.positions[x] - mesh.positions[w]).norm();
        w = x;
      }
      length.push_back(s);
    }
  }

  // Point at arc length s (taken modulo the loop's length) of loop `id`.
  Vec3 at(const TriMesh& mesh, int id, double s) const {
    const auto& a = arc[id];
    const auto& l = loops[id];
    const double total = length[id];
    if (total > 0) s = std::fmod(std::fmod(s, total) + total, total);
    size_t i = size_t(std::upper_bound(a.begin(), a.end(), s) - a.begin());
    i = i == 0 ? 0 : i - 1;
    const size_t j = (i + 1) % l.size();
    const double segment = (j == 0 ? total : a[j]) - a[i];
    const double u = segment > 0 ? std::clamp((s - a[i]) / segment, 0.0, 1.0) : 0.0;
    return (1 - u) * mesh.positions[l[i]] + u * mesh.positions[l[j]];
  }
};

// How an odd vertex was placed; a fallback only ever moves down this list.
enum Placement : uint8_t { kSurface = 0, kMidpointClosest = 1, kMidpoint = 2 };

// Faces with an angle below this are slivers: their odd vertices are relaxed.
constexpr double kSliverDegrees = 5.0;
constexpr int kShapePasses = 4;


}  // namespace

std::vector<Vec3> smoothVertexNormals(const TriMesh& mesh, int iterations) {
  std::vector<Vec3> n = vertexNormals(mesh.positions, mesh.triangles);
  std::vector<Vec3> sum(n.size());
  for (int it = 0; it < iterations; ++it) {
    std::fill(sum.begin(), sum.end(), Vec3::Zero());
    for (const Triangle& t : mesh.triangles) {
      const Vec3 s = n[t[0]] + n[t[1]] + n[t[2]];
      for (uint32_t v : t) sum[v] += s;
    }
    for (size_t v = 0; v < n.size(); ++v) {
      const double len = sum[v].norm();
      if (len > 0) n[v] = sum[v] / len;
    }
  }
  return n;
}

Vec3 smoothNormalAt(const TriMesh& mesh, const std::vector<Vec3>& vertexNormal, uint32_t f, const Vec3& p) {
  const Triangle& t = mesh.triangles[f];
  const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0)) return Vec3::Zero();
  const double wa = (c - b).cross(p - b).dot(n) / n2, wb = (a - c).cross(p - c).dot(n) / n2;
  const Vec3 m = wa * vertexNormal[t[0]] + wb * vertexNormal[t[1]] + (1 - wa - wb) * vertexNormal[t[2]];
  const double len = m.norm();
  return len > 0 ? Vec3(m / len) : Vec3(n / std::sqrt(n2));
}

// The smallest angle of triangle abc, in degrees (0 if degenerate).
double smallestAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 corner[3] = {a, b, c};
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const Vec3 u = corner[(k + 1) % 3] - corner[k], w = corner[(k + 2) % 3] - corner[k];
    const double nu = u.norm(), nw = w.norm();
    if (!(nu > 0 && nw > 0)) return 0;
    best = std::min(best, std::acos(std::clamp(u.dot(w) / (nu * nw), -1.0, 1.0)) * (180.0 / 3.14159265358979323846));
  }
  return best;
}

double facingInput(const metric::TriangleBvh& bvh, const TriMesh& mesh, const std::vector<Vec3>& vertexNormal,
                   const Vec3& a, const Vec3& b, const Vec3& c, uint32_t* hint) {
  const metric::NearestHit hit = bvh.nearest((a + b + c) / 3.0, hint ? *hint : metric::TriangleBvh::kNoFace);
  if (hit.face == metric::TriangleBvh::kNoFace) return 0;
  if (hint) *hint = hit.face;
  return (b - a).cross(c - a).dot(smoothNormalAt(mesh, vertexNormal, hit.face, hit.point));
}

StatusOr<SemiRegularMesh> resample(const TriMesh& mesh, const BaseMesh& base, int levels,
                                   RemeshReport* report) {
  const uint32_t v0 = uint32_t(base.inputVertex.size());
  auto built = Hierarchy::build(v0, base.faces, levels);
  if (!built.ok()) return Status(built.status().code(), "base mesh: " + built.status().message());
  const Hierarchy& h = *built;

  const metric::TriangleBvh bvh(mesh);
  std::vector<Vec3> faceNormal(mesh.triangles.size());
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    const double len = n.norm();
    faceNormal[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
  }
  const BoundaryCurves curves(mesh);
  const std::vector<Vec3> vertexNormal = smoothVertexNormals(mesh);
  const InputSurface input{mesh, bvh, faceNormal, vertexNormal};
  const uint32_t vl = h.vertexCount(levels);
  std::vector<Vec3> positions(vl);
  std::vector<Vec3> surfaceNormal(vl, Vec3::Zero());  // the input's normal where each vertex lies
  std::vector<int> loopOf(vl, -1);
  std::vector<double> paramOf(vl, 0);
  for (uint32_t i = 0; i < v0; ++i) {
    const uint32_t v = base.inputVertex[i];
    positions[i] = mesh.positions[v];
    surfaceNormal[i] = vertexNormal[v];
    loopOf[i] = curves.loopOf[v];
    paramOf[i] = curves.paramOf[v];
  }


  PredictionScratch scratch;
  int level = 0;
  auto frame0 = [&](uint32_t e) -> Vec3 {
    const Edge& edge = h.edge(level, e);
    const Vec3 m = surfaceNormal[edge.vertex[0]] + surfaceNormal[edge.vertex[1]];
    const double len = m.norm();
    return len > 0 ? Vec3(m / len) : Vec3::Zero();
  };
  std::vector<uint8_t> placement, nearestPlaced, relaxed, smoothed;
  constexpr int kRelaxPasses = 6;
  // How each odd vertex ended up, for the report.
  enum Kind : uint8_t { kPierced, kClosest, kRelaxed, kSmoothed, kOffInput, kOnCurve };
  std::vector<uint8_t> kind(vl, kPierced);
  bool finestClean = false;  // no face of the finest level is flipped
  for (int j = 0; j < levels; ++j) {
    level = j;
    const uint32_t vj = h.vertexCount(j), edges = h.edgeCount(j);
    placement.assign(edges, kSurface);
    relaxed.assign(edges, 0);
    nearestPlaced.assign(edges, 0);
    for (uint32_t e = 0; e < edges; ++e) {
      const Edge& edge = h.edge(j, e);
      const uint32_t odd = h.oddVertex(j, e);
      const uint32_t a = edge.vertex[0], b = edge.vertex[1];
      if (edge.isBoundary() && loopOf[a] >= 0 && loopOf[a] == loopOf[b]) {
        // Face order runs a -> b, as the input's boundary half-edges do.
        const int id = loopOf[a];
        double delta = paramOf[b] - paramOf[a];
        if (delta <= 0) delta += curves.length[id];
        double s = paramOf[a] + 0.5 * delta;
        if (s >= curves.length[id]) s -= curves.length[id];
        positions[odd] = curves.at(mesh, id, s);
        const metric::NearestHit near = bvh.nearest(positions[odd]);
        surfaceNormal[odd] = near.face != ~0u ? input.normalAt(near.face, near.point) : frame0(e);
        loopOf[odd] = id;
        paramOf[odd] = s;
        continue;
      }
      const Vec3 prediction = predict(h, j, e, positions.data(), WaveletFilter::kButterfly, scratch);
      const Frame frame = localFrame(h, j, e, positions.data());
      const double cap = 0.5 * (positions[b] - positions[a]).norm();
      const metric::RayHit hit = bvh.nearestAlongLine(prediction, frame.normal, -cap, cap);
      if (hit.face != metric::RayHit().face && faceNormal[hit.face].dot(frame.normal) > 0.2) {
        positions[odd] = prediction + hit.t * frame.normal;
        surfaceNormal[odd] = input.normalAt(hit.face, positions[odd]);
        continue;
      }
      const metric::NearestHit near = bvh.nearest(prediction);
      if (near.face != ~0u && near.squaredDistance <= cap * cap && faceNormal[near.face].dot(frame.normal) > 0) {
        positions[odd] = near.point;
        surfaceNormal[odd] = input.normalAt(near.face, near.point);
        nearestPlaced[e] = 1;
        continue;
      }
      placement[e] = kMidpointClosest;
    }
    // The fallbacks, computed where needed.
    auto place = [&](uint32_t e) {
      const Edge& edge = h.edge(j, e);
      const uint32_t odd = h.oddVertex(j, e);
      const Vec3 mid = 0.5 * (positions[edge.vertex[0]] + positions[edge.vertex[1]]);
      if (placement[e] == kMidpointClosest) {
        const metric::NearestHit near = bvh.nearest(mid);
        positions[odd] = near.face != ~0u ? near.point : mid;
        surfaceNormal[odd] = near.face != ~0u ? input.normalAt(near.face, near.point) : frame0(e);
      } else if (placement[e] == kMidpoint) {
        positions[odd] = mid;
        surfaceNormal[odd] = frame0(e);
      }
    };
    for (uint32_t e = 0; e < edges; ++e)
      if (placement[e] != kSurface) place(e);

    // Fold-over repair: children must face the way the input does where they lie.
    const std::vector<Triangle>& parents = h.faces(j);
    const std::vector<Triangle>& children = h.faces(j + 1);
    // Terminates: every pass demotes at least one vertex, and states only go down.
    for (int pass = 0;; ++pass) {
      std::vector<uint32_t> demote;
      for (uint32_t f = 0; f < parents.size(); ++f) {
        const Triangle& p = parents[f];
        const Vec3 np = (positions[p[1]] - positions[p[0]]).cross(positions[p[2]] - positions[p[0]]);
        const double lp = np.norm();
        if (!(lp > 0)) continue;
        for (int k = 0; k < 4; ++k) {
          const Triangle& c = children[4 * f + k];
          const Vec3 nc = (positions[c[1]] - positions[c[0]]).cross(positions[c[2]] - positions[c[0]]);
          const double lc = nc.norm();
          // Folded: facing against the input where it lies (or degenerate).
          const Vec3 sn = surfaceNormal[c[0]] + surfaceNormal[c[1]] + surfaceNormal[c[2]];
          if (lc > 1e-9 * lp && nc.dot(sn) > 1e-3 * lc * sn.norm()) continue;
          for (uint32_t v : c)
            if (v >= vj) demote.push_back(v - vj);
        }
      }
      if (demote.empty()) break;
      bool changed = false;
      std::sort(demote.begin(), demote.end());
      demote.erase(std::unique(demote.begin(), demote.end()), demote.end());
      if (pass < kRelaxPasses) {
        // First, tangential relaxation: towards the centroid of the fine one-ring in the
        // input's tangent plane, then back onto the surface. Keeps the vertex on the
        // input, where a midpoint would leave it.
        for (uint32_t e : demote) {
          const uint32_t odd = h.oddVertex(j, e);
          if (loopOf[odd] >= 0) continue;  // boundary vertices stay on their curve
          uint32_t ringBuffer[64];
          const size_t valence = h.oneRing(j + 1, odd, ringBuffer, 64);
          if (valence == 0 || valence > 64) continue;
          Vec3 centroid = Vec3::Zero();
          for (size_t i = 0; i < valence; ++i) centroid += positions[ringBuffer[i]];
          centroid /= double(valence);
          const Vec3 n = surfaceNormal[odd];
          Vec3 step = centroid - positions[odd];
          step -= step.dot(n) * n;
          const metric::NearestHit near = bvh.nearest(positions[odd] + step);
          if (near.face == ~0u) continue;
          positions[odd] = near.point;
          surfaceNormal[odd] = input.normalAt(near.face, near.point);
          relaxed[e] = 1;
          changed = true;
        }
        if (changed) continue;
      }
      for (uint32_t e : demote) {
        if (placement[e] == kMidpoint) continue;
        // The closest point to the midpoint first: it stays on the input.
        placement[e] = uint8_t(placement[e] + 1);
        place(e);
        changed = true;
      }
      if (!changed) break;
    }
    // Shape relaxation: odd vertices of slivers move towards their fine one-ring's
    // centroid in the input's tangent plane, then back onto the input along its normal,
    // when that raises the smallest angle around them and turns no face against the
    // input (or unfolds some). Only vertices of slivers and of faces still folded move, so
    // that the rest keep their purely normal details.
    smoothed.assign(edges, 0);
    // Face abc turned against the input's normals at its corners.
    auto folded = [&](uint32_t a, uint32_t b, uint32_t c) {
      const Vec3 nc = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
      const Vec3 sn = surfaceNormal[a] + surfaceNormal[b] + surfaceNormal[c];
      return !(nc.dot(sn) > 1e-3 * nc.norm() * sn.norm());
    };
    auto foldedAround = [&](uint32_t odd, const uint32_t* ring, size_t valence, double* smallest) {
      int folds = 0;
      double m = 180;
      for (size_t i = 0; i < valence; ++i) {
        const uint32_t r0 = ring[i], r1 = ring[(i + 1) % valence];
        folds += folded(odd, r0, r1);
        m = std::min(m, smallestAngle(positions[odd], positions[r0], positions[r1]));
      }
      *smallest = m;
      return folds;
    };
    for (int pass = 0; pass < kShapePasses; ++pass) {
      std::vector<uint32_t> slivers;
      for (const Triangle& c : children) {
        // A sliver, or still folded against the input (what the repair above left).
        const bool bad = smallestAngle(positions[c[0]], positions[c[1]], positions[c[2]]) < kSliverDegrees ||
                         folded(c[0], c[1], c[2]);
        if (bad)
          for (uint32_t v : c)
            if (v >= vj) slivers.push_back(v - vj);
      }
      std::sort(slivers.begin(), slivers.end());
      slivers.erase(std::unique(slivers.begin(), slivers.end()), slivers.end());
      size_t moved = 0;
      for (uint32_t e : slivers) {
        const uint32_t odd = h.oddVertex(j, e);
        if (loopOf[odd] >= 0) continue;  // boundary vertices stay on their curve
        uint32_t ringBuffer[64];
        bool onBoundary = false;
        const size_t valence = h.oneRing(j + 1, odd, ringBuffer, 64, &onBoundary);
        if (onBoundary || valence < 3 || valence > 64) continue;
        double before = 0;
        const int foldsBefore = foldedAround(odd, ringBuffer, valence, &before);
        Vec3 centroid = Vec3::Zero();
        double reach = 0;
        for (size_t i = 0; i < valence; ++i) {
          centroid += positions[ringBuffer[i]];
          reach = std::max(reach, (positions[ringBuffer[i]] - positions[odd]).norm());
        }
        centroid /= double(valence);
        const Vec3 start = positions[odd], startNormal = surfaceNormal[odd];
        Vec3 step = centroid - start;
        step -= step.dot(startNormal) * startNormal;
        bool accepted = false;
        for (double lambda : {0.25, 0.5, 1.0}) {  // the smallest move that helps
          const Vec3 target = start + lambda * step;
          const metric::RayHit hit = bvh.nearestAlongLine(target, startNormal, -reach, reach);
          if (hit.face != metric::RayHit().face && faceNormal[hit.face].dot(startNormal) > 0.2) {
            positions[odd] = target + hit.t * startNormal;
            surfaceNormal[odd] = input.normalAt(hit.face, positions[odd]);
          } else {
            const metric::NearestHit near = bvh.nearest(target);
            if (near.face == ~0u) continue;
            positions[odd] = near.point;
            surfaceNormal[odd] = input.normalAt(near.face, near.point);
          }
          double after = 0;
          const int foldsAfter = foldedAround(odd, ringBuffer, valence, &after);
          if (foldsAfter < foldsBefore || (foldsAfter == foldsBefore && after > before + 1e-6)) {
            accepted = true;
            break;
          }
          positions[odd] = start;
          surfaceNormal[odd] = startNormal;
        }
        if (!accepted) continue;
        placement[e] = kSurface;  // on the input now, whatever it was before
        smoothed[e] = 1;
        ++moved;
      }
      if (moved == 0) break;
    }

    // Repaired level by level, as a coarse flip is inherited by the children.
    finestClean = unfoldLevel(input, h, j + 1, vj, loopOf, &positions, &surfaceNormal, [&](uint32_t v, bool onInput) {
      const uint32_t e = v - vj;
      placement[e] = onInput ? kSurface : kMidpoint;
      relaxed[e] = onInput;
      smoothed[e] = 0;
      nearestPlaced[e] = 0;
    });

    for (uint32_t e = 0; e < edges; ++e) {
      const uint32_t odd = h.oddVertex(j, e);
      if (placement[e] == kSurface) {
        if (loopOf[odd] >= 0) kind[odd] = kOnCurve;
        else if (smoothed[e]) kind[odd] = kSmoothed;
        else if (relaxed[e]) kind[odd] = kRelaxed;
        else if (nearestPlaced[e]) kind[odd] = kClosest;
        else kind[odd] = kPierced;
      } else if (placement[e] == kMidpointClosest) {
        kind[odd] = kClosest;
      } else {
        kind[odd] = kOffInput;
        // A boundary odd vertex keeps its curve parameter, so that its children return
        // to the curve.
      }
    }
  }
  // Last, on the finest mesh every non-base vertex may move: a flip next to a vertex of
  // a coarser level (or in a crumple of the input around a base vertex) that no odd
  // vertex of the finest level could unfold alone.
  if (!finestClean)
    finestClean = unfoldLevel(input, h, levels, v0, loopOf, &positions, &surfaceNormal,
                              [&](uint32_t v, bool onInput) { kind[v] = onInput ? kRelaxed : kOffInput; });
  // Then a face still flipped moves its movable corners together.
  if (!finestClean) unfoldCorners(input, h, v0, loopOf, &positions, &surfaceNormal, [&](uint32_t v) { kind[v] = kRelaxed; });
  if (report) {
    size_t count[6] = {0, 0, 0, 0, 0, 0};
    for (uint32_t v = v0; v < vl; ++v) ++count[kind[v]];
    report->pierced = count[kPierced];
    report->closestPoint = count[kClosest];
    report->relaxed = count[kRelaxed];
    report->smoothed = count[kSmoothed];
    report->midpoint = count[kOffInput];
    report->boundaryCurve = count[kOnCurve];
  }
  SemiRegularMesh sr;
  sr.baseVertexCount = v0;
  sr.baseFaces = base.faces;
  sr.levels = levels;
  sr.positions = std::move(positions);
  return sr;
}

}  // namespace patchwave::remeshing
