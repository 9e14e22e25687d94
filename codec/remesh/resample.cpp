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
#include <optional>
#include <unordered_map>

#include "core/constants.h"
#include "core/edge_key.h"
#include "hierarchy/hierarchy.h"
#include "metric/bvh.h"
#include "remesh/remesh_internal.h"
#include "wavelet/transform.h"

namespace patchwave::remeshing {

namespace {

// The input's boundary loops as arc-length parametrised polylines.
struct BoundaryCurves {
  std::vector<int> loopOf;      // per input vertex, -1 inside
  std::vector<double> paramOf;  // per input vertex, arc length from its loop's start
  std::vector<std::vector<uint32_t>> loops;
  std::vector<std::vector<double>> arc;  // cumulative length at each loop vertex
  std::vector<double> length;

  explicit BoundaryCurves(const TriMesh& mesh) {
    const size_t n = mesh.positions.size();
    std::unordered_map<uint64_t, int> use;
    for (const Triangle& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) ++use[edgeKey(t[k], t[(k + 1) % 3])];
    std::vector<uint32_t> next(n, kNone);
    for (const Triangle& t : mesh.triangles)
      for (int k = 0; k < 3; ++k)
        if (use[edgeKey(t[k], t[(k + 1) % 3])] == 1) next[t[k]] = t[(k + 1) % 3];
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

// Passes of shape relaxation per level, and fold-over repair passes that relax
// tangentially before falling back down the placements.
constexpr int kShapePasses = 4;
constexpr int kRelaxPasses = 6;

// How each odd vertex ended up, for the report.
enum Kind : uint8_t { kPierced, kClosest, kRelaxed, kSmoothed, kOffInput, kOnCurve, kOnCrease, kParametric, kKinds };

// A pierced crossing is accepted when its parameter lies within this many edge lengths of
// the odd vertex's own: farther, it is another sheet (a thin part's other side) or another
// fold of the surface. (A normal crossing and a parameter part by a fraction of an edge
// where the surface is curved and the base flat: 0.5 edges rejected 40 % on the horse.)
constexpr double kParameterReach = 2.0;

// Barycentric coordinates, in their base face, of the corners of face f of a level: the
// base face's corners, halved down the face's child indices (hierarchy.h's numbering).
std::array<std::array<double, 3>, 3> cornersInBase(int level, uint32_t f) {
  std::array<std::array<double, 3>, 3> c{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  auto mid = [](const std::array<double, 3>& x, const std::array<double, 3>& y) {
    return std::array<double, 3>{0.5 * (x[0] + y[0]), 0.5 * (x[1] + y[1]), 0.5 * (x[2] + y[2])};
  };
  for (int j = level - 1; j >= 0; --j) {
    const uint32_t child = (f >> (2 * j)) & 3;
    const auto m0 = mid(c[0], c[1]), m1 = mid(c[1], c[2]), m2 = mid(c[2], c[0]);
    if (child == 0)
      c = {c[0], m0, m2};
    else if (child == 1)
      c = {m0, c[1], m1};
    else if (child == 2)
      c = {m2, m1, c[2]};
    else
      c = {m0, m1, m2};
  }
  return c;
}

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

Vec3 smoothNormalAt(const TriMesh& mesh, const std::vector<Vec3>& cornerNormal, uint32_t f, const Vec3& p) {
  const Triangle& t = mesh.triangles[f];
  const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0)) return Vec3::Zero();
  const double wa = (c - b).cross(p - b).dot(n) / n2, wb = (a - c).cross(p - c).dot(n) / n2;
  const Vec3 m = wa * cornerNormal[3 * f] + wb * cornerNormal[3 * f + 1] + (1 - wa - wb) * cornerNormal[3 * f + 2];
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
    best = std::min(best, std::acos(std::clamp(u.dot(w) / (nu * nw), -1.0, 1.0)) * (180.0 / kPi));
  }
  return best;
}

double facingInput(const metric::TriangleBvh& bvh, const TriMesh& mesh, const std::vector<Vec3>& cornerNormal,
                   const Vec3& a, const Vec3& b, const Vec3& c, uint32_t* hint) {
  const metric::NearestHit hit = bvh.nearest((a + b + c) / 3.0, hint ? *hint : kNone);
  if (hit.face == kNone) return 0;
  if (hint) *hint = hit.face;
  return (b - a).cross(c - a).dot(smoothNormalAt(mesh, cornerNormal, hit.face, hit.point));
}

std::vector<Vec3> unitFaceNormals(const TriMesh& mesh) {
  std::vector<Vec3> faceNormal(mesh.triangles.size());
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    const double len = n.norm();
    faceNormal[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
  }
  return faceNormal;
}

namespace {

// The quadrisection's state: per vertex of the finest level where it is, the input's
// normal there, the boundary curve it lies on and how it was placed; per edge of the
// level being split (j), how its odd vertex (vj + e) stands.
struct Resampler {
  const InputSurface& input;
  const BoundaryCurves& curves;
  const CreaseChains& creases;
  const Hierarchy& h;
  const uint32_t baseVertices;
  std::vector<Vec3> positions;
  std::vector<Vec3> surfaceNormal;  // the input's normal where each vertex lies
  std::vector<int> loopOf;          // per vertex, its input boundary loop (-1 inside)
  std::vector<double> paramOf;      // and its arc length along that loop
  std::vector<uint8_t> kind;        // per vertex, a Kind
  PredictionScratch scratch;
  int j = 0;
  uint32_t vj = 0, edges = 0;
  std::vector<uint8_t> placement, nearestPlaced, relaxed, smoothed;  // per edge of level j
  std::vector<CreaseSpan> span;             // per edge of level j: its crease chain (kNone: none)
  const InputByParameter* param = nullptr;  // the parametrization's inverse, if the base has one
  const std::vector<Triangle>* baseFaces = nullptr;
  std::vector<uint8_t> parametric;  // per edge of level j: placed at its parametric point
  uint32_t paramHint = kNone;

  Resampler(const InputSurface& surface, const BoundaryCurves& boundaries, const CreaseChains& chains,
            const Hierarchy& hierarchy, const BaseMesh& base)
      : input(surface),
        curves(boundaries),
        creases(chains),
        h(hierarchy),
        baseVertices(uint32_t(base.inputVertex.size())) {
    const uint32_t vl = h.vertexCount(h.levels());
    positions.resize(vl);
    surfaceNormal.assign(vl, Vec3::Zero());
    loopOf.assign(vl, -1);
    paramOf.assign(vl, 0);
    kind.assign(vl, kPierced);
    for (uint32_t i = 0; i < baseVertices; ++i) {
      const uint32_t v = base.inputVertex[i];
      positions[i] = input.mesh.positions[v];
      surfaceNormal[i] = input.vertexNormal[v];
      loopOf[i] = curves.loopOf[v];
      paramOf[i] = curves.paramOf[v];
    }
    baseSpans(base);
  }

  // Splits level `level` into the next; returns whether no face of the new level is left
  // flipped. `progress`: placing takes the first 60 %, the repairs the rest.
  bool quadrisect(int level, const FractionSink& progress) {
    j = level;
    vj = h.vertexCount(j);
    edges = h.edgeCount(j);
    placement.assign(edges, kSurface);
    relaxed.assign(edges, 0);
    parametric.assign(edges, 0);
    nearestPlaced.assign(edges, 0);
    for (uint32_t e = 0; e < edges; ++e) {
      if (progress) progress(0.6 * double(e) / double(edges));
      placeOdd(e);
    }
    for (uint32_t e = 0; e < edges; ++e)  // the fallbacks, computed where needed
      if (placement[e] != kSurface) placeFallback(e);
    repairFolds();
    relaxShapes();
    if (progress) progress(0.7);
    // Repaired level by level, as a coarse flip is inherited by the children.
    const bool clean = unfoldLevel(
        input, h, j + 1, vj, loopOf, &positions, &surfaceNormal,
        [this](uint32_t v, bool onInput) { unfolded(v - vj, onInput); }, partOf(progress, 0.7, 1.0));
    recordKinds();
    splitSpans();
    return clean;
  }

  // Last, on the finest mesh every non-base vertex may move: a flip next to a vertex of a
  // coarser level (or in a crumple of the input around a base vertex) that no odd vertex
  // of the finest level could unfold alone. Then a face still flipped moves its movable
  // corners together.
  void unfoldFinest() {
    const bool clean = unfoldLevel(input, h, h.levels(), baseVertices, loopOf, &positions, &surfaceNormal,
                                   [this](uint32_t v, bool onInput) { kind[v] = onInput ? kRelaxed : kOffInput; });
    if (!clean)
      unfoldCorners(input, h, baseVertices, loopOf, &positions, &surfaceNormal,
                    [this](uint32_t v) { kind[v] = kRelaxed; });
  }

  void countPlacements(RemeshReport* report) const {
    size_t count[kKinds] = {};
    for (uint32_t v = baseVertices; v < kind.size(); ++v) ++count[kind[v]];
    report->pierced = count[kPierced];
    report->closestPoint = count[kClosest];
    report->relaxed = count[kRelaxed];
    report->smoothed = count[kSmoothed];
    report->midpoint = count[kOffInput];
    report->boundaryCurve = count[kOnCurve];
    report->creaseCurve = count[kOnCrease];
    report->parametric = count[kParametric];
  }

 private:
  void setOnInput(uint32_t v, uint32_t face, const Vec3& p) {
    positions[v] = p;
    surfaceNormal[v] = input.normalAt(face, p);
  }

  // The crossing of x + t n, |t| <= reach, nearest to x, if the input faces along n there.
  bool pierce(uint32_t v, const Vec3& x, const Vec3& n, double reach) {
    const metric::RayHit hit = input.bvh.nearestAlongLine(x, n, -reach, reach);
    if (hit.face == metric::RayHit().face || !(input.faceNormal[hit.face].dot(n) > 0.2)) return false;
    setOnInput(v, hit.face, x + hit.t * n);
    return true;
  }

  // The normalised mean of the surface normals at edge e's ends.
  Vec3 edgeNormal(uint32_t e) const {
    const Edge& edge = h.edge(j, e);
    const Vec3 m = surfaceNormal[edge.vertex[0]] + surfaceNormal[edge.vertex[1]];
    const double len = m.norm();
    return len > 0 ? Vec3(m / len) : Vec3::Zero();
  }

  // Level 0's crease edges, from the base's.
  void baseSpans(const BaseMesh& base) {
    span.assign(h.edgeCount(0), CreaseSpan{});
    std::unordered_map<uint64_t, const CreaseSpan*> byEdge;
    for (const CreaseSpan& c : base.creases) byEdge[edgeKey(c.a, c.b)] = &c;
    for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
      const Edge& edge = h.edge(0, e);
      auto it = byEdge.find(edgeKey(edge.vertex[0], edge.vertex[1]));
      if (it == byEdge.end()) continue;
      const CreaseSpan& c = *it->second;
      span[e] = c.a == edge.vertex[0] ? c : CreaseSpan{c.b, c.a, c.chain, c.s1, c.s0};
    }
  }

  // The next level's crease edges: both halves of each (the children of an edge of level
  // j start with its halves, at vertex[0] first).
  void splitSpans() {
    std::vector<CreaseSpan> next(j + 1 < h.levels() ? h.edgeCount(j + 1) : 0);
    for (uint32_t e = 0; e < edges && !next.empty(); ++e) {
      const CreaseSpan& c = span[e];
      if (c.chain == kNone) continue;
      uint32_t children[4];
      h.edgeChildren(j, e, children);
      const uint32_t odd = h.oddVertex(j, e);
      const double mid = 0.5 * (c.s0 + c.s1);
      const CreaseSpan halves[2] = {{c.a, odd, c.chain, c.s0, mid}, {odd, c.b, c.chain, mid, c.s1}};
      for (int k = 0; k < 2; ++k) {
        const Edge& child = h.edge(j + 1, children[k]);
        const CreaseSpan& half = halves[k];
        next[children[k]] = child.vertex[0] == half.a ? half : CreaseSpan{half.b, half.a, half.chain, half.s1, half.s0};
      }
    }
    span = std::move(next);
  }

  // The arc-length midpoint of the crease chain between the edge's ends.
  void placeOnCrease(uint32_t e) {
    const CreaseSpan& c = span[e];
    const uint32_t odd = h.oddVertex(j, e);
    positions[odd] = creases.at(input.mesh, c.chain, 0.5 * (c.s0 + c.s1));
    surfaceNormal[odd] = edgeNormal(e);
    loopOf[odd] = int(curves.loops.size() + c.chain);  // stays on its chain: nothing relaxes it
  }

  // Edge e's odd vertex's parameter: the midpoint, in their base face, of its ends'
  // places, as a point of the base surface.
  Vec3 parameterOfOdd(uint32_t e) const {
    const Edge& edge = h.edge(j, e);
    const uint32_t f = edge.face[0];
    const Triangle& t = h.faces(j)[f];
    const auto corner = cornersInBase(j, f);
    std::array<double, 3> w{0, 0, 0};
    for (int k = 0; k < 3; ++k)
      if (t[k] == edge.vertex[0] || t[k] == edge.vertex[1])
        for (int c = 0; c < 3; ++c) w[c] += 0.5 * corner[k][c];
    const Triangle& base = (*baseFaces)[Hierarchy::baseAncestor(j, f)];
    return w[0] * positions[base[0]] + w[1] * positions[base[1]] + w[2] * positions[base[2]];
  }

  // The first place of edge e's odd vertex: a boundary edge's on its curve; else pierced
  // along the decoder's frame normal through the Butterfly prediction, else the closest
  // point to the prediction if near and facing alike, else a fallback.
  void placeOdd(uint32_t e) {
    const Edge& edge = h.edge(j, e);
    const uint32_t a = edge.vertex[0], b = edge.vertex[1];
    if (span[e].chain != kNone) return placeOnCrease(e);
    if (edge.isBoundary() && loopOf[a] >= 0 && loopOf[a] == loopOf[b]) return placeOnCurve(e);
    const uint32_t odd = h.oddVertex(j, e);
    const Vec3 prediction = predict(h, j, e, positions.data(), WaveletFilter::kButterfly, scratch);
    const Frame frame = localFrame(h, j, e, positions.data());
    const double cap = 0.5 * (positions[b] - positions[a]).norm();
    if (param) return placeByParameter(e, odd, prediction, frame.normal, cap);
    if (pierce(odd, prediction, frame.normal, cap)) return;
    const metric::NearestHit near = input.bvh.nearest(prediction);
    if (near.face != ~0u && near.squaredDistance <= cap * cap && input.faceNormal[near.face].dot(frame.normal) > 0) {
      setOnInput(odd, near.face, near.point);
      nearestPlaced[e] = 1;
      return;
    }
    placement[e] = kMidpointClosest;
  }

  // Guided by the parametrization: of the nearest normal crossings ahead and behind (on
  // sheets facing along the normal), the one whose parameter is nearer the odd vertex's
  // own, if near enough (the right sheet); else the input point with that parameter.
  void placeByParameter(uint32_t e, uint32_t odd, const Vec3& prediction, const Vec3& normal, double cap) {
    const Vec3 q = parameterOfOdd(e);
    uint32_t bestFace = kNone;
    Vec3 best = Vec3::Zero();
    double bestDistance = kParameterReach * 2 * cap;
    for (const auto& [t0, t1] : {std::pair{0.0, cap}, std::pair{-cap, 0.0}}) {
      const metric::RayHit hit = input.bvh.nearestAlongLine(prediction, normal, t0, t1);
      if (hit.face == metric::RayHit().face || !(input.faceNormal[hit.face].dot(normal) > 0.2)) continue;
      const Vec3 x = prediction + hit.t * normal;
      const double d = (param->parameterOf(hit.face, x) - q).norm();
      if (d <= bestDistance) bestDistance = d, best = x, bestFace = hit.face;
    }
    if (bestFace != kNone) return setOnInput(odd, bestFace, best);
    const Vec3 p = param->at(q, &paramHint);
    const metric::NearestHit near = input.bvh.nearest(p);
    if (near.face == kNone) {
      placement[e] = kMidpointClosest;
      return;
    }
    setOnInput(odd, near.face, p);
    parametric[e] = 1;
  }

  // The arc-length midpoint of the input boundary between the edge's ends; face order
  // runs a -> b, as the input's boundary half-edges do.
  void placeOnCurve(uint32_t e) {
    const Edge& edge = h.edge(j, e);
    const uint32_t odd = h.oddVertex(j, e);
    const uint32_t a = edge.vertex[0], b = edge.vertex[1];
    const int id = loopOf[a];
    double delta = paramOf[b] - paramOf[a];
    if (delta <= 0) delta += curves.length[id];
    double s = paramOf[a] + 0.5 * delta;
    if (s >= curves.length[id]) s -= curves.length[id];
    positions[odd] = curves.at(input.mesh, id, s);
    const metric::NearestHit near = input.bvh.nearest(positions[odd]);
    surfaceNormal[odd] = near.face != ~0u ? input.normalAt(near.face, near.point) : edgeNormal(e);
    loopOf[odd] = id;
    paramOf[odd] = s;
  }

  // Edge e's odd vertex by its fallback placement: the closest point to the edge midpoint,
  // or the midpoint itself.
  void placeFallback(uint32_t e) {
    const Edge& edge = h.edge(j, e);
    const uint32_t odd = h.oddVertex(j, e);
    const Vec3 mid = 0.5 * (positions[edge.vertex[0]] + positions[edge.vertex[1]]);
    if (placement[e] == kMidpointClosest) {
      const metric::NearestHit near = input.bvh.nearest(mid);
      positions[odd] = near.face != ~0u ? near.point : mid;
      surfaceNormal[odd] = near.face != ~0u ? input.normalAt(near.face, near.point) : edgeNormal(e);
    } else if (placement[e] == kMidpoint) {
      positions[odd] = mid;
      surfaceNormal[odd] = edgeNormal(e);
    }
  }

  // The odd corners of child face c, as edges of level j.
  void addOddCorners(const Triangle& c, std::vector<uint32_t>* out) const {
    for (uint32_t v : c)
      if (v >= vj) out->push_back(v - vj);
  }

  // Fold-over repair: children must face the way the input does where they lie.
  // Terminates: every pass relaxes or demotes at least one vertex, relaxing only for
  // kRelaxPasses passes, and states only go down.
  void repairFolds() {
    for (int pass = 0;; ++pass) {
      std::vector<uint32_t> folded = foldedChildren();
      if (folded.empty()) break;
      sortUnique(&folded);
      if (pass < kRelaxPasses && relaxTangentially(folded)) continue;
      if (!demote(folded)) break;
    }
  }

  // The odd corners of children facing against the input where they lie (or degenerate).
  std::vector<uint32_t> foldedChildren() const {
    const std::vector<Triangle>& parents = h.faces(j);
    const std::vector<Triangle>& children = h.faces(j + 1);
    std::vector<uint32_t> folded;
    for (uint32_t f = 0; f < parents.size(); ++f) {
      const Triangle& p = parents[f];
      const Vec3 np = (positions[p[1]] - positions[p[0]]).cross(positions[p[2]] - positions[p[0]]);
      const double lp = np.norm();
      if (!(lp > 0)) continue;
      for (int k = 0; k < 4; ++k) {
        const Triangle& c = children[4 * f + k];
        const Vec3 nc = (positions[c[1]] - positions[c[0]]).cross(positions[c[2]] - positions[c[0]]);
        const double lc = nc.norm();
        const Vec3 sn = surfaceNormal[c[0]] + surfaceNormal[c[1]] + surfaceNormal[c[2]];
        if (lc > 1e-9 * lp && nc.dot(sn) > 1e-3 * lc * sn.norm()) continue;
        addOddCorners(c, &folded);
      }
    }
    return folded;
  }

  // Towards the centroid of the fine one-ring in the input's tangent plane, then back
  // onto the surface: keeps the vertex on the input, where a midpoint would leave it.
  // Returns whether any moved.
  bool relaxTangentially(const std::vector<uint32_t>& folded) {
    bool changed = false;
    for (uint32_t e : folded) {
      const uint32_t odd = h.oddVertex(j, e);
      if (loopOf[odd] >= 0) continue;  // boundary vertices stay on their curve
      uint32_t ring[kMaxRing];
      const size_t valence = h.oneRing(j + 1, odd, ring, kMaxRing);
      if (valence == 0 || valence > kMaxRing) continue;
      Vec3 centroid = Vec3::Zero();
      for (size_t i = 0; i < valence; ++i) centroid += positions[ring[i]];
      centroid /= double(valence);
      const Vec3 n = surfaceNormal[odd];
      Vec3 step = centroid - positions[odd];
      step -= step.dot(n) * n;
      const metric::NearestHit near = input.bvh.nearest(positions[odd] + step);
      if (near.face == ~0u) continue;
      setOnInput(odd, near.face, near.point);
      relaxed[e] = 1;
      changed = true;
    }
    return changed;
  }

  // One placement down (the closest point to the midpoint first: it stays on the
  // input); returns whether any could go down.
  bool demote(const std::vector<uint32_t>& folded) {
    bool changed = false;
    for (uint32_t e : folded) {
      if (placement[e] == kMidpoint || span[e].chain != kNone) continue;  // creases stay on their chain
      placement[e] = uint8_t(placement[e] + 1);
      placeFallback(e);
      changed = true;
    }
    return changed;
  }

  // Shape relaxation: odd vertices of slivers and of faces still folded move towards
  // their fine one-ring's centroid when that raises the smallest angle around them and
  // turns no face against the input (or unfolds some); the rest keep their purely normal
  // details.
  void relaxShapes() {
    smoothed.assign(edges, 0);
    for (int pass = 0; pass < kShapePasses; ++pass) {
      std::vector<uint32_t> bad;  // of slivers, or of faces the repair above left folded
      for (const Triangle& c : h.faces(j + 1))
        if (sliver(c) || folded(c[0], c[1], c[2])) addOddCorners(c, &bad);
      sortUnique(&bad);
      size_t moved = 0;
      for (uint32_t e : bad) {
        if (!relaxShape(e)) continue;
        placement[e] = kSurface;  // on the input now, whatever it was before
        smoothed[e] = 1;
        ++moved;
      }
      if (moved == 0) break;
    }
  }

  bool sliver(const Triangle& c) const {
    return smallestAngle(positions[c[0]], positions[c[1]], positions[c[2]]) < kSliverDegrees;
  }

  // Face abc turned against the input's normals at its corners.
  bool folded(uint32_t a, uint32_t b, uint32_t c) const {
    const Vec3 nc = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
    const Vec3 sn = surfaceNormal[a] + surfaceNormal[b] + surfaceNormal[c];
    return !(nc.dot(sn) > 1e-3 * nc.norm() * sn.norm());
  }

  // Folded faces around `odd` and, in `smallest`, the smallest angle among them all.
  int foldedAround(uint32_t odd, const uint32_t* ring, size_t valence, double* smallest) const {
    int folds = 0;
    double m = 180;
    for (size_t i = 0; i < valence; ++i) {
      const uint32_t r0 = ring[i], r1 = ring[(i + 1) % valence];
      folds += folded(odd, r0, r1);
      m = std::min(m, smallestAngle(positions[odd], positions[r0], positions[r1]));
    }
    *smallest = m;
    return folds;
  }

  // Moves edge e's odd vertex the smallest step towards its ring's centroid (in the
  // tangent plane, then back onto the input along its normal) that folds fewer faces
  // around it or widens its smallest angle; returns whether one did.
  bool relaxShape(uint32_t e) {
    const uint32_t odd = h.oddVertex(j, e);
    if (loopOf[odd] >= 0) return false;  // boundary vertices stay on their curve
    uint32_t ring[kMaxRing];
    bool onBoundary = false;
    const size_t valence = h.oneRing(j + 1, odd, ring, kMaxRing, &onBoundary);
    if (onBoundary || valence < 3 || valence > kMaxRing) return false;
    double before = 0;
    const int foldsBefore = foldedAround(odd, ring, valence, &before);
    Vec3 centroid = Vec3::Zero();
    double reach = 0;
    for (size_t i = 0; i < valence; ++i) {
      centroid += positions[ring[i]];
      reach = std::max(reach, (positions[ring[i]] - positions[odd]).norm());
    }
    centroid /= double(valence);
    const Vec3 start = positions[odd], startNormal = surfaceNormal[odd];
    Vec3 step = centroid - start;
    step -= step.dot(startNormal) * startNormal;
    for (double lambda : {0.25, 0.5, 1.0}) {
      const Vec3 target = start + lambda * step;
      if (!pierce(odd, target, startNormal, reach)) {
        const metric::NearestHit near = input.bvh.nearest(target);
        if (near.face == ~0u) continue;
        setOnInput(odd, near.face, near.point);
      }
      double after = 0;
      const int foldsAfter = foldedAround(odd, ring, valence, &after);
      if (foldsAfter < foldsBefore || (foldsAfter == foldsBefore && after > before + 1e-6)) return true;
      positions[odd] = start;
      surfaceNormal[odd] = startNormal;
    }
    return false;
  }

  // unfoldLevel moved edge e's odd vertex, onto the input or off it.
  void unfolded(uint32_t e, bool onInput) {
    placement[e] = onInput ? kSurface : kMidpoint;
    relaxed[e] = onInput;
    smoothed[e] = 0;
    nearestPlaced[e] = 0;
    parametric[e] = 0;
  }

  void recordKinds() {
    for (uint32_t e = 0; e < edges; ++e) {
      const uint32_t odd = h.oddVertex(j, e);
      if (placement[e] == kSurface) {
        if (span[e].chain != kNone)
          kind[odd] = kOnCrease;
        else if (loopOf[odd] >= 0)
          kind[odd] = kOnCurve;
        else if (smoothed[e])
          kind[odd] = kSmoothed;
        else if (relaxed[e])
          kind[odd] = kRelaxed;
        else if (nearestPlaced[e])
          kind[odd] = kClosest;
        else if (parametric[e])
          kind[odd] = kParametric;
        else
          kind[odd] = kPierced;
      } else {
        // Off the input, a boundary odd vertex keeps its curve parameter, so that its
        // children return to the curve.
        kind[odd] = placement[e] == kMidpointClosest ? kClosest : kOffInput;
      }
    }
  }
};

}  // namespace

std::vector<uint8_t> baseCreaseFlags(const Hierarchy& h, const BaseMesh& base) {
  std::unordered_map<uint64_t, uint8_t> crease;
  for (const CreaseSpan& c : base.creases) crease[edgeKey(c.a, c.b)] = 1;
  std::vector<uint8_t> flags(h.edgeCount(0), 0);
  for (uint32_t e = 0; e < flags.size() && !crease.empty(); ++e)
    flags[e] = crease.count(edgeKey(h.edge(0, e).vertex[0], h.edge(0, e).vertex[1])) > 0;
  return flags;
}

StatusOr<SemiRegularMesh> resample(const TriMesh& mesh, const BaseMesh& base, int levels, const CreaseChains& creases,
                                   RemeshReport* report, const FractionSink& progress, FitRequest fit) {
  auto built = Hierarchy::build(uint32_t(base.inputVertex.size()), base.faces, levels);
  if (!built.ok()) return Status(built.status().code(), "base mesh: " + built.status().message());
  // Predicted as the decoder will: along the creases the bundle tags.
  PW_RETURN_IF_ERROR(built->markCreases(baseCreaseFlags(*built, base)));
  const metric::TriangleBvh bvh(mesh);
  const std::vector<Vec3> faceNormal = unitFaceNormals(mesh);
  const BoundaryCurves curves(mesh);
  const std::vector<Vec3> vertexNormal = smoothVertexNormals(mesh);
  const std::vector<Vec3> cornerNormal = smoothCornerNormals(mesh, creases);
  const InputSurface input{mesh, bvh, faceNormal, vertexNormal, cornerNormal};
  Resampler r(input, curves, creases, *built, base);
  std::optional<InputByParameter> param;
  if (base.param.size() == mesh.positions.size()) {
    std::vector<Vec3> basePositions;
    for (const uint32_t v : base.inputVertex) basePositions.push_back(mesh.positions[v]);
    param.emplace(mesh, base.param, basePositions, base.faces);
    r.param = &*param;
    r.baseFaces = &base.faces;
  }
  bool finestClean = false;  // no face of the finest level is flipped
  // Each level's share of the progress as its edges' (about 4^j), the finest unfolding
  // the last 5 %.
  const double total = (std::pow(4.0, levels) - 1) / 3;
  for (int j = 0; j < levels; ++j) {
    const double done = (std::pow(4.0, j) - 1) / 3;
    finestClean = r.quadrisect(j, partOf(progress, 0.95 * done / total, 0.95 * (done + std::pow(4.0, j)) / total));
  }
  if (!finestClean) r.unfoldFinest();
  if (report) r.countPlacements(report);
  if (fit.enabled) {
    const FitReport f = fitLevels(mesh, *built, fit.threads, &r.positions);
    if (report) {
      report->fitMoved = f.moved;
      report->fitReverted = f.reverted;
    }
  }
  SemiRegularMesh sr;
  sr.baseVertexCount = r.baseVertices;
  sr.baseFaces = base.faces;
  sr.levels = levels;
  sr.positions = std::move(r.positions);
  return sr;
}

}  // namespace patchwave::remeshing
