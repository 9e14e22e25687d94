// Subdivision-connectivity detection by repeated inverse 1-to-4 splits.
//
// In a 1-to-4 split every fine face is a corner face (one even = coarse vertex, two odd =
// edge midpoints) or a central face (three odd). Types propagate across edges: a corner
// face meets corner faces across its two edges at the even vertex and the central face
// across its odd-odd edge; a central face meets three corner faces. One face's type
// therefore fixes its whole component. A vertex whose valence no odd vertex can have
// (interior 6, boundary 4) must be even and seeds the propagation; a component with
// none is tried with each of the four types of one face.
#include <algorithm>
#include <string>
#include <unordered_map>

#include "hierarchy/vertex_map.h"
#include "patchwave/semi_regular.h"

namespace patchwave {

namespace {

constexpr uint8_t kUnset = 255, kCentral = 3;  // face type: 0..2 = corner with even local vertex k

inline uint32_t next3(uint32_t k) { return k == 2 ? 0 : k + 1; }

struct CoarseLevel {
  std::vector<Triangle> faces;           // coarse faces, input vertex ids
  hierarchy_detail::OddVertexTable odd;  // coarse edge -> its odd vertex (input id)
};

inline uint32_t cornerOf(const Triangle& t, uint32_t v) { return t[0] == v ? 0 : t[1] == v ? 1 : 2; }

// Types every face of the component of `seed` starting from `seedType`; false on conflict.
bool propagate(const Hierarchy& h, uint32_t seed, uint8_t seedType, std::vector<uint8_t>& type,
               std::vector<uint8_t>& label, std::vector<uint32_t>& touched) {
  const auto& faces = h.faces(0);
  std::vector<uint32_t> queue{seed};
  type[seed] = seedType;
  touched.push_back(seed);
  auto assign = [&](uint32_t g, uint8_t t) {
    if (type[g] == kUnset) {
      type[g] = t;
      touched.push_back(g);
      queue.push_back(g);
      return true;
    }
    return type[g] == t;
  };
  for (size_t qi = 0; qi < queue.size(); ++qi) {
    const uint32_t f = queue[qi];
    const uint8_t t = type[f];
    for (uint32_t k = 0; k < 3; ++k) {
      const uint8_t want = (t != kCentral && k == t) ? 1 : 0;  // 1 = even
      uint8_t& l = label[faces[f][k]];
      if (l == kUnset)
        l = want;
      else if (l != want)
        return false;
    }
    for (uint32_t l = 0; l < 3; ++l) {
      const uint32_t e = h.faceEdges(0, f)[l];
      const uint32_t g = h.otherFace(0, e, f);
      const bool oddOdd = t == kCentral || l == next3(t);
      if (g == kNone) {
        if (oddOdd) return false;  // central edges are never on a boundary
        continue;
      }
      uint8_t gt;
      if (t == kCentral)
        gt = uint8_t(cornerOf(faces[g], h.oppositeVertex(0, e, g)));
      else if (oddOdd)
        gt = kCentral;
      else
        gt = uint8_t(cornerOf(faces[g], faces[f][t]));
      if (!assign(g, gt)) return false;
    }
  }
  return true;
}

// One inverse split of `faces` over `vertexCount` ids; false when there is none.
bool inverseSplit(uint32_t vertexCount, const std::vector<Triangle>& faces, CoarseLevel* out) {
  if (faces.size() % 4 != 0 || faces.size() < 4) return false;
  auto built = Hierarchy::build(vertexCount, faces, 0);
  if (!built.ok()) return false;
  const Hierarchy& h = *built;
  const uint32_t F = uint32_t(faces.size());
  std::vector<uint8_t> type(F, kUnset), label(vertexCount, kUnset);
  std::vector<uint32_t> touched, ring(64);
  std::vector<uint8_t> inComponent(F, 0);

  for (uint32_t start = 0; start < F; ++start) {
    if (type[start] != kUnset) continue;
    // This component's faces, to look for a vertex that must be even.
    std::vector<uint32_t> component{start};
    inComponent[start] = 1;
    for (size_t i = 0; i < component.size(); ++i)
      for (uint32_t e : h.faceEdges(0, component[i])) {
        const uint32_t g = h.otherFace(0, e, component[i]);
        if (g != kNone && !inComponent[g]) inComponent[g] = 1, component.push_back(g);
      }
    uint32_t seedFace = kNone, seedCorner = 0;
    for (uint32_t f : component) {
      for (uint32_t k = 0; k < 3 && seedFace == kNone; ++k) {
        bool boundary = false;
        const size_t valence = h.oneRing(0, faces[f][k], ring.data(), ring.size(), &boundary);
        if (valence != (boundary ? 4u : 6u)) seedFace = f, seedCorner = k;
      }
      if (seedFace != kNone) break;
    }
    std::vector<uint8_t> tries;
    if (seedFace != kNone)
      tries = {uint8_t(seedCorner)};
    else
      seedFace = start, tries = {0, 1, 2, kCentral};
    bool ok = false;
    for (uint8_t t : tries) {
      touched.clear();
      if (propagate(h, seedFace, t, type, label, touched)) {
        ok = true;
        break;
      }
      for (uint32_t f : touched) {
        type[f] = kUnset;
        for (uint32_t v : faces[f]) label[v] = kUnset;
      }
    }
    if (!ok) return false;
  }

  // Coarse faces from the central ones; each odd vertex must sit on exactly one coarse edge.
  out->faces.clear();
  out->odd.clear();
  std::unordered_map<uint32_t, uint64_t> edgeOfOdd;
  for (uint32_t f = 0; f < F; ++f) {
    if (type[f] != kCentral) continue;
    const auto& fe = h.faceEdges(0, f);
    const uint32_t corner[3] = {h.oppositeVertex(0, fe[2], h.otherFace(0, fe[2], f)),
                                h.oppositeVertex(0, fe[0], h.otherFace(0, fe[0], f)),
                                h.oppositeVertex(0, fe[1], h.otherFace(0, fe[1], f))};
    out->faces.push_back({corner[0], corner[1], corner[2]});
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t m = faces[f][k];  // m_k lies on coarse edge (corner k, corner k+1)
      const uint64_t key = edgeKey(corner[k], corner[next3(k)]);
      auto [it, fresh] = edgeOfOdd.emplace(m, key);
      if (!fresh && it->second != key) return false;
      auto [jt, freshEdge] = out->odd.emplace(key, m);
      if (!freshEdge && jt->second != m) return false;
    }
  }
  return out->faces.size() * 4 == F;
}

}  // namespace

StatusOr<SemiRegularMesh> detectSubdivision(const TriMesh& mesh, int maxLevels) {
  const uint32_t V = uint32_t(mesh.positions.size());
  {
    std::vector<uint8_t> used(V, 0);
    for (const Triangle& t : mesh.triangles)
      for (uint32_t v : t)
        if (v < V) used[v] = 1;
    for (uint32_t v = 0; v < V; ++v)
      if (!used[v]) return TopologyError("vertex " + std::to_string(v) + " is not used by any face");
  }
  // Validates the input (manifold, oriented) before any splitting.
  {
    auto check = Hierarchy::build(V, mesh.triangles, 0);
    if (!check.ok()) return check.status();
  }

  std::vector<CoarseLevel> steps;  // steps[i]: the split from coarser level to level L - i
  std::vector<Triangle> current = mesh.triangles;
  while (int(steps.size()) < maxLevels) {
    CoarseLevel coarse;
    if (!inverseSplit(V, current, &coarse)) break;
    current = coarse.faces;
    steps.push_back(std::move(coarse));
  }

  SemiRegularMesh sr;
  sr.levels = int(steps.size());
  // Base vertices in increasing input order, so the result does not depend on face order.
  std::vector<uint32_t> baseIndex(V, kNone);
  for (const Triangle& t : current)
    for (uint32_t v : t) baseIndex[v] = 0;
  for (uint32_t v = 0; v < V; ++v)
    if (baseIndex[v] == 0) {
      baseIndex[v] = uint32_t(sr.inputIndex.size());
      sr.inputIndex.push_back(v);
    }
  sr.baseVertexCount = uint32_t(sr.inputIndex.size());
  sr.baseFaces = current;
  for (Triangle& t : sr.baseFaces)
    for (uint32_t& v : t) v = baseIndex[v];

  auto built = Hierarchy::build(sr.baseVertexCount, sr.baseFaces, sr.levels);
  if (!built.ok()) return built.status();
  const Hierarchy& h = *built;
  std::vector<hierarchy_detail::OddVertexTable> oddOfLevel(sr.levels);
  for (int j = 0; j < sr.levels; ++j) oddOfLevel[j] = std::move(steps[sr.levels - 1 - j].odd);
  PW_RETURN_IF_ERROR(hierarchy_detail::extendVertexMap(h, oddOfLevel, &sr.inputIndex));
  if (sr.inputIndex.size() != V) return TopologyError("inverse split does not cover every vertex");

  // Proof of the result: the implicit finest faces are exactly the input faces.
  if (!sameFaces(h.faces(sr.levels), sr.inputIndex, mesh.triangles))
    return TopologyError("detected hierarchy does not reproduce the input faces");

  sr.positions.resize(V);
  for (uint32_t i = 0; i < V; ++i) sr.positions[i] = mesh.positions[sr.inputIndex[i]];
  return sr;
}

StatusOr<TriMesh> toTriMesh(const SemiRegularMesh& sr) {
  auto built = Hierarchy::build(sr.baseVertexCount, sr.baseFaces, sr.levels);
  if (!built.ok()) return built.status();
  if (sr.positions.size() != built->vertexCount(sr.levels))
    return InvalidArgument("semi-regular mesh has " + std::to_string(sr.positions.size()) +
                           " positions, its hierarchy " + std::to_string(built->vertexCount(sr.levels)));
  TriMesh m;
  m.positions = sr.positions;
  m.triangles = built->faces(sr.levels);
  return m;
}

}  // namespace patchwave

namespace patchwave {

StatusOr<SemiRegularMesh> renumberOntoBase(const SemiRegularMesh& sr, uint32_t baseVertexCount,
                                           const std::vector<Triangle>& baseFaces,
                                           const std::vector<uint32_t>& baseVertexToOld) {
  if (baseVertexToOld.size() != baseVertexCount || baseVertexCount != sr.baseVertexCount)
    return InvalidArgument("renumbering: base vertex map does not match the base");
  auto oldBuilt = Hierarchy::build(sr.baseVertexCount, sr.baseFaces, sr.levels);
  if (!oldBuilt.ok()) return oldBuilt.status();
  auto newBuilt = Hierarchy::build(baseVertexCount, baseFaces, sr.levels);
  if (!newBuilt.ok()) return newBuilt.status();
  const Hierarchy& old = *oldBuilt;
  if (sr.positions.size() != old.vertexCount(sr.levels))
    return InvalidArgument("renumbering: positions do not match the hierarchy");
  std::vector<hierarchy_detail::OddVertexTable> oddOfLevel(sr.levels);
  for (int j = 0; j < sr.levels; ++j) {
    oddOfLevel[j].reserve(old.edgeCount(j));
    for (uint32_t e = 0; e < old.edgeCount(j); ++e) {
      const Edge& edge = old.edge(j, e);
      oddOfLevel[j].emplace(edgeKey(edge.vertex[0], edge.vertex[1]), old.oddVertex(j, e));
    }
  }
  std::vector<uint32_t> toOld = baseVertexToOld;
  PW_RETURN_IF_ERROR(hierarchy_detail::extendVertexMap(*newBuilt, oddOfLevel, &toOld));
  SemiRegularMesh out;
  out.baseVertexCount = baseVertexCount;
  out.baseFaces = baseFaces;
  out.levels = sr.levels;
  out.positions.resize(toOld.size());
  out.inputIndex.resize(toOld.size());
  for (size_t i = 0; i < toOld.size(); ++i) {
    out.positions[i] = sr.positions[toOld[i]];
    out.inputIndex[i] = sr.inputIndex.empty() ? toOld[i] : sr.inputIndex[toOld[i]];
  }
  return out;
}

}  // namespace patchwave
