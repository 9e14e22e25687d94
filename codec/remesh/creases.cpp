// Sharp creases of the input: edges whose two faces meet at a dihedral angle above the
// threshold, joined into chains between corners (a vertex on one crease edge, on three or
// more, on the boundary, or where a chain turns sharply), each an arc-length polyline.
// The decimator keeps them as base edges and the resampler puts their odd vertices on
// them, so that no face of any level straddles a crease.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/constants.h"
#include "core/disjoint_sets.h"
#include "core/edge_key.h"
#include "remesh/remesh_internal.h"

namespace patchwave::remeshing {

namespace {

// A chain turning by more than this at a vertex has a corner there.
constexpr double kCornerTurnDegrees = 120.0;
// Chains of fewer edges are noise, not features, unless they join two junctions.
constexpr size_t kMinChainEdges = 3;
// A chain that ends in nothing at both ends (no junction, no boundary) is a feature only
// if its faces part by this many times the threshold on average: a CAD part's fading
// crease does (fandisk: 76 degrees), a scan's folds mostly do not (the bunny's part by
// 44 to 59 degrees at the 40-degree default, and tagging them cost 1.3 dB of its remesh).
constexpr double kFreeChainAngleFactor = 1.5;

struct EdgeFaces {
  uint32_t a, b;
  uint32_t face[2] = {kNone, kNone};
};

// Every edge with its faces (a manifold mesh has at most two).
std::vector<EdgeFaces> edgeFaces(const TriMesh& mesh) {
  std::unordered_map<uint64_t, uint32_t> index;
  std::vector<EdgeFaces> edges;
  for (uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      auto [it, added] = index.emplace(edgeKey(a, b), uint32_t(edges.size()));
      if (added) edges.push_back({a, b});
      EdgeFaces& e = edges[it->second];
      (e.face[0] == kNone ? e.face[0] : e.face[1]) = f;
    }
  return edges;
}

Vec3 faceNormal(const TriMesh& mesh, uint32_t f) {
  const Triangle& t = mesh.triangles[f];
  const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

// The crease edges as an adjacency: per vertex its crease neighbours; with the dihedral
// angle of each crease edge (degrees) in `angles`.
std::vector<std::vector<uint32_t>> creaseGraph(const TriMesh& mesh, double angleDegrees,
                                               std::unordered_map<uint64_t, double>* angles) {
  const double cosLimit = std::cos(angleDegrees * kPi / 180.0);
  std::vector<std::vector<uint32_t>> next(mesh.positions.size());
  for (const EdgeFaces& e : edgeFaces(mesh)) {
    if (e.face[1] == kNone) continue;  // boundaries are curves of their own
    const Vec3 n0 = faceNormal(mesh, e.face[0]), n1 = faceNormal(mesh, e.face[1]);
    if (n0.squaredNorm() == 0 || n1.squaredNorm() == 0 || n0.dot(n1) > cosLimit) continue;
    next[e.a].push_back(e.b);
    next[e.b].push_back(e.a);
    (*angles)[edgeKey(e.a, e.b)] = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) * 180.0 / kPi;
  }
  return next;
}

// Whether an open chain is noise: too short (but between two junctions), or between two
// free ends (no junction, no boundary) with faces that part by less than
// kFreeChainAngleFactor times the threshold.
bool noiseChain(const std::vector<uint32_t>& chain, const std::vector<std::vector<uint32_t>>& next,
                const std::vector<uint8_t>& boundary, const std::unordered_map<uint64_t, double>& angles,
                double angleDegrees) {
  double sum = 0;
  for (size_t i = 0; i + 1 < chain.size(); ++i) sum += angles.at(edgeKey(chain[i], chain[i + 1]));
  const bool weak = sum / double(chain.size() - 1) < kFreeChainAngleFactor * angleDegrees;
  const bool junctions = next[chain.front()].size() >= 3 && next[chain.back()].size() >= 3;
  if (chain.size() - 1 < kMinChainEdges) return !junctions;
  auto free = [&](uint32_t v) { return next[v].size() == 1 && !boundary[v]; };
  return free(chain.front()) && free(chain.back()) && weak;
}

std::vector<uint8_t> boundaryVertices(const TriMesh& mesh) {
  std::vector<uint8_t> boundary(mesh.positions.size(), 0);
  for (const EdgeFaces& e : edgeFaces(mesh))
    if (e.face[1] == kNone) boundary[e.a] = boundary[e.b] = 1;
  return boundary;
}

// Corners: where chains end, meet, touch the boundary or turn sharply.
std::vector<uint8_t> cornersOf(const TriMesh& mesh, const std::vector<std::vector<uint32_t>>& next,
                               const std::vector<uint8_t>& boundary) {
  const double cosTurn = std::cos(kCornerTurnDegrees * kPi / 180.0);
  std::vector<uint8_t> corner(next.size(), 0);
  for (uint32_t v = 0; v < next.size(); ++v) {
    if (next[v].empty()) continue;
    if (next[v].size() != 2 || boundary[v]) {
      corner[v] = 1;
      continue;
    }
    const Vec3 in = mesh.positions[v] - mesh.positions[next[v][0]],
               out = mesh.positions[next[v][1]] - mesh.positions[v];
    corner[v] = !(in.dot(out) > cosTurn * in.norm() * out.norm());
  }
  return corner;
}

// Walks the chain leaving `from` towards `to`, marking its edges, until a corner or the
// start (a closed loop).
std::vector<uint32_t> walkChain(const std::vector<std::vector<uint32_t>>& next, const std::vector<uint8_t>& corner,
                                uint32_t from, uint32_t to, std::unordered_map<uint64_t, uint8_t>* used) {
  std::vector<uint32_t> chain{from};
  uint32_t prev = from, v = to;
  (*used)[edgeKey(from, to)] = 1;
  while (true) {
    chain.push_back(v);
    if (corner[v] || v == from) break;
    const uint32_t w = next[v][0] == prev ? next[v][1] : next[v][0];
    if ((*used)[edgeKey(v, w)]) break;
    (*used)[edgeKey(v, w)] = 1;
    prev = v;
    v = w;
  }
  return chain;
}

}  // namespace

CreaseChains findCreases(const TriMesh& mesh, double angleDegrees) {
  CreaseChains c;
  c.chainOf.assign(mesh.positions.size(), kNone);
  c.paramOf.assign(mesh.positions.size(), 0);
  c.corner.assign(mesh.positions.size(), 0);
  if (!(angleDegrees > 0)) return c;
  std::unordered_map<uint64_t, double> angles;
  std::vector<std::vector<uint32_t>> next = creaseGraph(mesh, angleDegrees, &angles);
  const std::vector<uint8_t> boundary = boundaryVertices(mesh);
  // A scan's noise makes short crease fragments and folds that fade at both ends, a CAD
  // part's edges long chains between junctions: noise chains go (noiseChain), until none
  // is left to drop.
  for (int pass = 0; pass < 4; ++pass) {
    const std::vector<uint8_t> corner = cornersOf(mesh, next, boundary);
    std::unordered_map<uint64_t, uint8_t> used;
    std::vector<std::vector<uint32_t>> drop;
    for (uint32_t v = 0; v < next.size(); ++v)
      for (const uint32_t w : (corner[v] ? next[v] : std::vector<uint32_t>{}))
        if (!used[edgeKey(v, w)]) {
          std::vector<uint32_t> chain = walkChain(next, corner, v, w, &used);
          if (noiseChain(chain, next, boundary, angles, angleDegrees)) drop.push_back(std::move(chain));
        }
    for (uint32_t v = 0; v < next.size(); ++v)  // short closed loops without corners
      if (!corner[v] && !next[v].empty() && !used[edgeKey(v, next[v][0])]) {
        std::vector<uint32_t> chain = walkChain(next, corner, v, next[v][0], &used);
        if (chain.size() - 1 < kMinChainEdges) drop.push_back(std::move(chain));
      }
    if (drop.empty()) break;
    for (const std::vector<uint32_t>& chain : drop)
      for (size_t i = 0; i + 1 < chain.size(); ++i) {
        auto& a = next[chain[i]];
        auto& b = next[chain[i + 1]];
        a.erase(std::remove(a.begin(), a.end(), chain[i + 1]), a.end());
        b.erase(std::remove(b.begin(), b.end(), chain[i]), b.end());
      }
  }
  c.corner = cornersOf(mesh, next, boundary);
  std::unordered_map<uint64_t, uint8_t> used;
  auto add = [&](const std::vector<uint32_t>& chain) {
    const uint32_t id = uint32_t(c.chains.size());
    std::vector<double> arc{0};
    for (size_t i = 1; i < chain.size(); ++i)
      arc.push_back(arc.back() + (mesh.positions[chain[i]] - mesh.positions[chain[i - 1]]).norm());
    const bool closed = chain.front() == chain.back();
    for (size_t i = 0; i < chain.size(); ++i)
      if (!c.corner[chain[i]]) {
        c.chainOf[chain[i]] = id;
        c.paramOf[chain[i]] = arc[i];
      }
    c.chains.push_back(chain);
    c.arc.push_back(arc);
    c.closed.push_back(closed);
  };
  // Open chains from every corner, then closed loops without corners.
  for (uint32_t v = 0; v < next.size(); ++v)
    if (c.corner[v])
      for (const uint32_t w : next[v])
        if (!used[edgeKey(v, w)]) add(walkChain(next, c.corner, v, w, &used));
  for (uint32_t v = 0; v < next.size(); ++v)
    if (!c.corner[v] && !next[v].empty() && !used[edgeKey(v, next[v][0])])
      add(walkChain(next, c.corner, v, next[v][0], &used));
  for (const auto& chain : c.chains) c.creaseVertices += chain.size() - 1;
  return c;
}

Vec3 CreaseChains::at(const TriMesh& mesh, uint32_t chain, double s) const {
  const std::vector<double>& a = arc[chain];
  const std::vector<uint32_t>& l = chains[chain];
  const double total = a.back();
  if (closed[chain] && total > 0) s = std::fmod(std::fmod(s, total) + total, total);
  s = std::clamp(s, 0.0, total);
  size_t i = size_t(std::upper_bound(a.begin(), a.end(), s) - a.begin());
  i = std::min(i == 0 ? size_t(0) : i - 1, a.size() - 2);
  const double segment = a[i + 1] - a[i];
  const double u = segment > 0 ? std::clamp((s - a[i]) / segment, 0.0, 1.0) : 0.0;
  return (1 - u) * mesh.positions[l[i]] + u * mesh.positions[l[i + 1]];
}

std::vector<CreaseSpan> CreaseChains::inputEdges() const {
  std::vector<CreaseSpan> spans;
  for (uint32_t c = 0; c < chains.size(); ++c)
    for (size_t i = 0; i + 1 < chains[c].size(); ++i)
      spans.push_back({chains[c][i], chains[c][i + 1], c, arc[c][i], arc[c][i + 1]});
  return spans;
}

std::vector<Vec3> smoothCornerNormals(const TriMesh& mesh, const CreaseChains& creases, int iterations) {
  const size_t F = mesh.triangles.size();
  std::vector<Vec3> corner(3 * F);
  if (creases.empty()) {  // one sector a vertex: the vertex normals, as they are
    const std::vector<Vec3> n = smoothVertexNormals(mesh, iterations);
    for (size_t f = 0; f < F; ++f)
      for (int k = 0; k < 3; ++k) corner[3 * f + k] = n[mesh.triangles[f][k]];
    return corner;
  }
  // Sectors: a vertex's corners joined across the edges at it that are not creases.
  std::unordered_map<uint64_t, uint8_t> isCrease;
  for (const CreaseSpan& e : creases.inputEdges()) isCrease[edgeKey(e.a, e.b)] = 1;
  DisjointSets sector(3 * F);
  for (const EdgeFaces& e : edgeFaces(mesh)) {
    if (e.face[1] == kNone || isCrease.count(edgeKey(e.a, e.b))) continue;
    for (const uint32_t v : {e.a, e.b}) {
      const Triangle &t0 = mesh.triangles[e.face[0]], &t1 = mesh.triangles[e.face[1]];
      const uint32_t c0 = 3 * e.face[0] + uint32_t(std::find(t0.begin(), t0.end(), v) - t0.begin());
      const uint32_t c1 = 3 * e.face[1] + uint32_t(std::find(t1.begin(), t1.end(), v) - t1.begin());
      sector.unite(c0, c1);
    }
  }
  // Area-weighted face normals summed per sector, then `iterations` averagings of the
  // faces' corner sums within sectors (as smoothVertexNormals does within vertices).
  std::vector<Vec3> faceSum(F), sum(3 * F);
  for (size_t f = 0; f < F; ++f) {
    const Triangle& t = mesh.triangles[f];
    faceSum[f] = (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
  }
  for (int round = 0; round <= iterations; ++round) {
    std::fill(sum.begin(), sum.end(), Vec3::Zero());
    for (uint32_t c = 0; c < 3 * F; ++c) sum[sector.find(c)] += faceSum[c / 3];
    for (uint32_t c = 0; c < 3 * F; ++c) {
      const Vec3& s = sum[sector.find(c)];
      const double len = s.norm();
      if (len > 0) corner[c] = s / len;
    }
    for (size_t f = 0; f < F; ++f) faceSum[f] = corner[3 * f] + corner[3 * f + 1] + corner[3 * f + 2];
  }
  return corner;
}

}  // namespace patchwave::remeshing
