// Quadrisection of the base with every new vertex on the input surface, normal-first:
// the odd vertex of an interior edge is where the line through its Butterfly prediction
// along the decoder's frame normal (wavelet.h predict / localFrame, the exact values a
// decoder computes) meets the input nearest to the prediction, so its detail is almost
// one scalar. A missing or implausible crossing (farther than half the edge, or on a
// sheet facing the other way) falls back to the closest surface point to the
// prediction. Where a child face would turn against its parent, its odd vertices fall
// back step by step to the closest point of the edge midpoint, then to the midpoint
// itself, whose children are coplanar with the parent: no level can fold over.
// Boundary edges take the arc-length midpoint of the input boundary between their
// endpoints, so boundary loops stay on the input's boundary curves.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "metric/bvh.h"
#include "patchwave/hierarchy.h"
#include "patchwave/wavelet.h"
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

}  // namespace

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

  const uint32_t vl = h.vertexCount(levels);
  std::vector<Vec3> positions(vl);
  std::vector<int> loopOf(vl, -1);
  std::vector<double> paramOf(vl, 0);
  for (uint32_t i = 0; i < v0; ++i) {
    const uint32_t v = base.inputVertex[i];
    positions[i] = mesh.positions[v];
    loopOf[i] = curves.loopOf[v];
    paramOf[i] = curves.paramOf[v];
  }

  PredictionScratch scratch;
  std::vector<uint8_t> placement, nearestPlaced;
    size_t pierced = 0, closest = 0, closestMid = 0, midpoints = 0, boundary = 0;
  for (int j = 0; j < levels; ++j) {
    const uint32_t vj = h.vertexCount(j), edges = h.edgeCount(j);
    placement.assign(edges, kSurface);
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
        continue;
      }
      const metric::NearestHit near = bvh.nearest(prediction);
      if (near.face != ~0u && near.squaredDistance <= cap * cap && faceNormal[near.face].dot(frame.normal) > 0) {
        positions[odd] = near.point;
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
      } else if (placement[e] == kMidpoint) {
        positions[odd] = mid;
      }
    };
    for (uint32_t e = 0; e < edges; ++e)
      if (placement[e] != kSurface) place(e);

    // Fold-over repair: children must face their parent's way.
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
          if (lc > 1e-9 * lp && nc.dot(np) > 1e-3 * lc * lp) continue;
          for (uint32_t v : c)
            if (v >= vj) demote.push_back(v - vj);
        }
      }
      if (demote.empty()) break;
      bool changed = false;
      for (uint32_t e : demote) {
        if (placement[e] == kMidpoint) continue;
        placement[e] = pass >= 2 ? uint8_t(kMidpoint) : uint8_t(placement[e] + 1);
        place(e);
        changed = true;
      }
      if (!changed) break;
    }
    for (uint32_t e = 0; e < edges; ++e) {
      const uint32_t odd = h.oddVertex(j, e);
      if (placement[e] == kSurface) {
        if (loopOf[odd] >= 0) ++boundary;
        else if (nearestPlaced[e]) ++closest;
        else ++pierced;
      } else if (placement[e] == kMidpointClosest) {
        ++closestMid;
      } else {
        ++midpoints;
        // A boundary odd vertex keeps its curve parameter, so that its children return
        // to the curve.
      }
    }
  }
  if (report) {
    report->pierced = pierced;
    report->closestPoint = closest + closestMid;
    report->midpoint = midpoints;
    report->boundaryCurve = boundary;
  }
  SemiRegularMesh sr;
  sr.baseVertexCount = v0;
  sr.baseFaces = base.faces;
  sr.levels = levels;
  sr.positions = std::move(positions);
  return sr;
}

}  // namespace patchwave::remeshing
