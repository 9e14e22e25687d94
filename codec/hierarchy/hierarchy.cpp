#include "hierarchy/hierarchy.h"
#include "core/message.h"
#include "hierarchy/corners.h"

#include <algorithm>
#include <string>

namespace patchwave {

using hierarchy_detail::localEdge;
using hierarchy_detail::next3;
using hierarchy_detail::prev3;

void Hierarchy::refineFaces(const Level& coarse, Level* fine) {
  const uint32_t coarseFaces = uint32_t(coarse.faces.size());
  const uint32_t n = coarse.vertexCount;
  fine->vertexCount = n + uint32_t(coarse.edges.size());
  // Appended in order rather than resized (no zero-filling pass over the finest level),
  // and written in place: a temporary assembled by 32-bit stores and copied by wider
  // loads stalls on store forwarding.
  fine->faces.clear();
  fine->faces.reserve(size_t(coarseFaces) * 4);
  auto appendFace = [&](uint32_t x, uint32_t y, uint32_t z) {
    Triangle& out = fine->faces.emplace_back();
    out[0] = x;
    out[1] = y;
    out[2] = z;
  };
  for (uint32_t f = 0; f < coarseFaces; ++f) {
    const Triangle& t = coarse.faces[f];
    const auto& fe = coarse.faceEdges[f];
    const uint32_t m0 = n + fe[0], m1 = n + fe[1], m2 = n + fe[2];
    appendFace(t[0], m0, m2);
    appendFace(m0, t[1], m1);
    appendFace(m2, m1, t[2]);
    appendFace(m0, m1, m2);
  }
}

void Hierarchy::refine(Level& coarse, Level* fine) {
  const uint32_t coarseFaces = uint32_t(coarse.faces.size());
  const uint32_t coarseEdges = uint32_t(coarse.edges.size());
  const uint32_t n = coarse.vertexCount;
  refineFaces(coarse, fine);
  fine->faceEdges.clear();
  fine->faceEdges.reserve(size_t(coarseFaces) * 4);

  // A fine edge is either half s of coarse edge E (key 2E+s, s = 0 at E's vertex[0]) or
  // the interior edge of coarse face f parallel to its local edge k (key 3f+k). Scanning
  // fine faces in order and numbering keys on first sight gives the level's numbering.
  std::vector<uint32_t> halfId(size_t(coarseEdges) * 2, kNone);
  std::vector<uint32_t> interiorId(size_t(coarseFaces) * 3, kNone);
  fine->edges.clear();
  fine->edges.reserve(size_t(coarseEdges) * 2 + size_t(coarseFaces) * 3);
  fine->parentEdge.clear();
  fine->parentEdge.reserve(fine->edges.capacity());

  for (uint32_t f = 0; f < coarseFaces; ++f) {
    const Triangle& t = coarse.faces[f];
    const auto& fe = coarse.faceEdges[f];
    auto halfAt = [&](uint32_t k, uint32_t corner) -> uint32_t* {
      const uint32_t e = fe[k];
      const uint32_t s = coarse.edges[e].vertex[0] == t[corner] ? 0 : 1;
      return &halfId[size_t(e) * 2 + s];
    };
    // For each child c and local edge l: the key slot and the parent edge.
    uint32_t* slot[4][3] = {{halfAt(0, 0), &interiorId[3 * f + 1], halfAt(2, 0)},
                            {halfAt(0, 1), halfAt(1, 1), &interiorId[3 * f + 2]},
                            {&interiorId[3 * f + 0], halfAt(1, 2), halfAt(2, 2)},
                            {&interiorId[3 * f + 2], &interiorId[3 * f + 0], &interiorId[3 * f + 1]}};
    const uint32_t parent[4][3] = {
        {fe[0], fe[1], fe[2]}, {fe[0], fe[1], fe[2]}, {fe[0], fe[1], fe[2]}, {fe[2], fe[0], fe[1]}};
    for (uint32_t c = 0; c < 4; ++c) {
      const uint32_t g = 4 * f + c;
      const Triangle& ft = fine->faces[g];
      fine->faceEdges.emplace_back();  // g, filled below
      for (uint32_t l = 0; l < 3; ++l) {
        uint32_t& id = *slot[c][l];
        if (id == kNone) {
          id = uint32_t(fine->edges.size());
          Edge& edge = fine->edges.emplace_back();  // in place, as the faces above
          edge.vertex[0] = ft[l];
          edge.vertex[1] = ft[next3(l)];
          edge.face[0] = g;
          edge.face[1] = kNone;
          fine->parentEdge.push_back(parent[c][l]);
        } else {
          fine->edges[id].face[1] = g;
        }
        fine->faceEdges[g][l] = id;
      }
    }
  }

  // Child edges of each coarse edge, in the documented order.
  auto& children = coarse.childEdges;
  children.assign(coarseEdges, {kNone, kNone, kNone, kNone});
  for (uint32_t e = 0; e < coarseEdges; ++e) {
    const Edge& edge = coarse.edges[e];
    auto& out = children[e];
    out[0] = halfId[size_t(e) * 2];
    out[1] = halfId[size_t(e) * 2 + 1];
    for (int side = 0; side < 2; ++side) {
      const uint32_t f = edge.face[side];
      if (f == kNone) continue;
      const uint32_t k = localEdge(coarse.faceEdges[f], e);
      out[2 + side] = interiorId[3 * f + k];
    }
  }

  // Start corners: an even vertex starts in the child face at the same corner; the odd
  // vertex of coarse edge local k of face f starts in child k+1 at corner k, whose local
  // edge k runs along the edge (so along the boundary if the edge is one).
  fine->startCorner.assign(fine->vertexCount, kNone);
  for (uint32_t v = 0; v < n; ++v) {
    const uint32_t c = coarse.startCorner[v];
    if (c != kNone) fine->startCorner[v] = (4 * (c / 3) + c % 3) * 3 + c % 3;
  }
  for (uint32_t e = 0; e < coarseEdges; ++e) {
    const uint32_t f = coarse.edges[e].face[0];
    const uint32_t k = localEdge(coarse.faceEdges[f], e);
    fine->startCorner[n + e] = (4 * f + next3(k)) * 3 + k;
  }
}

StatusOr<Hierarchy> Hierarchy::build(uint32_t baseVertexCount, const std::vector<Triangle>& baseFaces, int levels,
                                     FinestLevel finest) {
  if (levels < 0 || levels > kMaxLevels) return InvalidArgument(str("level count must be in 0..", kMaxLevels));
  // Every count must fit in 32 bits at the finest level.
  if ((uint64_t(baseFaces.size()) << (2 * levels)) >= 0xffffffffull / 3)
    return InvalidArgument(str(levels, " levels of ", baseFaces.size(), " base faces exceed 2^32 elements"));
  Hierarchy h;
  h.levels_.resize(levels + 1);
  PW_RETURN_IF_ERROR(buildBase(baseVertexCount, baseFaces, &h.levels_[0]));
  for (int j = 0; j < levels; ++j) {
    if (j + 1 == levels && finest == FinestLevel::kFacesOnly)
      refineFaces(h.levels_[j], &h.levels_[j + 1]);
    else
      refine(h.levels_[j], &h.levels_[j + 1]);
  }
  return h;
}

void Hierarchy::linkCreases(Level* L) {
  L->creaseDegree.assign(L->vertexCount, 0);
  L->creaseNext.assign(L->vertexCount, {kNone, kNone});
  for (uint32_t e = 0; e < L->edges.size(); ++e) {
    if (!L->crease[e]) continue;
    for (int k = 0; k < 2; ++k) {
      const uint32_t v = L->edges[e].vertex[k], w = L->edges[e].vertex[1 - k];
      if (L->creaseDegree[v] < 2) L->creaseNext[v][L->creaseDegree[v]] = w;
      ++L->creaseDegree[v];
    }
  }
}

Status Hierarchy::markCreases(const std::vector<uint8_t>& baseEdge) {
  Level& base = levels_[0];
  if (baseEdge.size() != base.edges.size())
    return InvalidArgument(str("creases: ", baseEdge.size(), " flags for ", base.edges.size(), " base edges"));
  for (uint32_t e = 0; e < baseEdge.size(); ++e)
    if (baseEdge[e] && base.edges[e].isBoundary())
      return InvalidArgument(str("creases: base edge ", e, " is a boundary edge"));
  bool any = false;
  for (const uint8_t f : baseEdge) any |= f != 0;
  for (Level& l : levels_) l.crease.clear();
  if (!any) return Status::Ok();
  base.crease.assign(baseEdge.begin(), baseEdge.end());
  for (uint8_t& f : base.crease) f = f != 0;
  for (size_t j = 0; j < levels_.size(); ++j) {
    Level& L = levels_[j];
    if (j > 0 && levels_[j - 1].childEdges.empty()) break;  // a faces-only level
    if (j > 0) {  // both halves of a crease edge (its first two children) are creases
      const Level& coarse = levels_[j - 1];
      L.crease.assign(L.edges.size(), 0);
      for (uint32_t e = 0; e < coarse.edges.size(); ++e)
        if (coarse.crease[e]) L.crease[coarse.childEdges[e][0]] = L.crease[coarse.childEdges[e][1]] = 1;
    }
    linkCreases(&L);
  }
  return Status::Ok();
}

uint32_t Hierarchy::creaseOther(int level, uint32_t v, uint32_t w) const {
  const Level& L = levels_[level];
  if (L.creaseDegree[v] != 2) return kNone;
  return L.creaseNext[v][0] == w ? L.creaseNext[v][1] : L.creaseNext[v][0];
}

int Hierarchy::vertexLevel(uint32_t v) const {
  int j = 0;
  while (j < levels() && v >= levels_[j].vertexCount) ++j;
  return j;
}

uint32_t Hierarchy::otherFace(int level, uint32_t e, uint32_t fromFace) const {
  const Edge& edge = levels_[level].edges[e];
  return edge.face[0] == fromFace ? edge.face[1] : edge.face[0];
}

uint32_t Hierarchy::oppositeVertex(int level, uint32_t e, uint32_t face) const {
  const uint32_t k = localEdge(levels_[level].faceEdges[face], e);
  return levels_[level].faces[face][prev3(k)];
}

size_t Hierarchy::oneRing(int level, uint32_t v, uint32_t* out, size_t capacity, bool* onBoundary) const {
  const Level& L = levels_[level];
  const uint32_t start = L.startCorner[v];
  if (onBoundary) *onBoundary = false;
  if (start == kNone) return 0;
  size_t count = 0;
  auto emit = [&](uint32_t x) {
    if (count < capacity) out[count] = x;
    ++count;
  };
  uint32_t f = start / 3, k = start % 3;
  emit(L.faces[f][next3(k)]);
  for (;;) {
    emit(L.faces[f][prev3(k)]);
    // Cross the edge (v, prev) to the next face counter-clockwise.
    const uint32_t e = L.faceEdges[f][prev3(k)];
    const uint32_t g = otherFace(level, e, f);
    if (g == kNone) {
      if (onBoundary) *onBoundary = true;
      break;
    }
    f = g;
    k = L.faces[g][0] == v ? 0 : L.faces[g][1] == v ? 1 : 2;
    if (f * 3 + k == start) {
      --count;  // the first neighbour came round again
      break;
    }
  }
  return count;
}

uint32_t Hierarchy::boundarySuccessor(int level, uint32_t v) const {
  const uint32_t c = levels_[level].startCorner[v];
  return levels_[level].faces[c / 3][next3(c % 3)];
}

uint32_t Hierarchy::boundaryPredecessor(int level, uint32_t v) const {
  // The last neighbour of a boundary ring; walking is O(valence) and allocation-free.
  const Level& L = levels_[level];
  uint32_t f = L.startCorner[v] / 3, k = L.startCorner[v] % 3;
  for (;;) {
    const uint32_t g = otherFace(level, L.faceEdges[f][prev3(k)], f);
    if (g == kNone) return L.faces[f][prev3(k)];
    f = g;
    k = L.faces[g][0] == v ? 0 : L.faces[g][1] == v ? 1 : 2;
  }
}

OddStencil Hierarchy::stencil(int level, uint32_t e) const {
  const Level& L = levels_[level];
  const Edge& edge = L.edges[e];
  OddStencil s;
  s.a = edge.vertex[0];
  s.b = edge.vertex[1];
  s.wing = {kNone, kNone, kNone, kNone};
  const bool creases = !L.crease.empty();
  auto wingAcross = [&](uint32_t face, uint32_t local) {
    const uint32_t x = L.faceEdges[face][local];
    const uint32_t g = otherFace(level, x, face);
    return g == kNone || (creases && L.crease[x]) ? kNone : oppositeVertex(level, x, g);
  };
  // face[0] lists the edge as (a, b): its local edge k is (a,b), k+1 is (b,c), k+2 is (c,a).
  const uint32_t f0 = edge.face[0];
  const uint32_t k0 = localEdge(L.faceEdges[f0], e);
  s.c = L.faces[f0][prev3(k0)];
  s.wing[0] = wingAcross(f0, prev3(k0));
  s.wing[1] = wingAcross(f0, next3(k0));
  const uint32_t f1 = edge.face[1];
  s.d = kNone;
  if (f1 != kNone) {
    // face[1] lists it as (b, a): local k is (b,a), k+1 is (a,d), k+2 is (d,b).
    const uint32_t k1 = localEdge(L.faceEdges[f1], e);
    s.d = L.faces[f1][prev3(k1)];
    s.wing[2] = wingAcross(f1, next3(k1));
    s.wing[3] = wingAcross(f1, prev3(k1));
  }
  finishStencil(level, e, &s);
  return s;
}

void Hierarchy::levelStencils(int level, UninitializedVector<OddStencil>* out) const {
  const Level& L = levels_[level];
  const uint32_t edgeCount = uint32_t(L.edges.size());
  const uint32_t faceCount = uint32_t(L.faces.size());
  // Per edge its local index in face[0] and face[1] (2 bits each), and per face corner
  // the vertex across that corner's local edge (kNone on a boundary): wing across local
  // edge l of face f is across[3f + l], and c, d are across the edge from the other side.
  std::vector<uint8_t> local(edgeCount, 0);
  std::vector<uint32_t> across(size_t(faceCount) * 3, kNone);
  for (uint32_t f = 0; f < faceCount; ++f)
    for (uint32_t l = 0; l < 3; ++l) {
      const uint32_t x = L.faceEdges[f][l];
      local[x] |= uint8_t(l << (L.edges[x].face[0] == f ? 0 : 2));
    }
  for (uint32_t x = 0; x < edgeCount; ++x) {
    const Edge& edge = L.edges[x];
    if (edge.face[1] == kNone) continue;
    const uint32_t l0 = local[x] & 3, l1 = local[x] >> 2;
    across[size_t(edge.face[0]) * 3 + l0] = L.faces[edge.face[1]][prev3(l1)];
    across[size_t(edge.face[1]) * 3 + l1] = L.faces[edge.face[0]][prev3(l0)];
  }
  const bool creases = !L.crease.empty();
  auto wing = [&](uint32_t f, uint32_t l) {
    return creases && L.crease[L.faceEdges[f][l]] ? kNone : across[size_t(f) * 3 + l];
  };
  out->resize(edgeCount);  // every field written below
  for (uint32_t e = 0; e < edgeCount; ++e) {
    const Edge& edge = L.edges[e];
    OddStencil& s = (*out)[e];
    s.a = edge.vertex[0];
    s.b = edge.vertex[1];
    s.before = s.after = kNone;
    s.boundary = s.crease = s.creaseA = s.creaseB = false;
    const uint32_t f0 = edge.face[0], k0 = local[e] & 3;
    s.c = L.faces[f0][prev3(k0)];
    s.wing[0] = wing(f0, prev3(k0));
    s.wing[1] = wing(f0, next3(k0));
    const uint32_t f1 = edge.face[1];
    if (f1 != kNone) {
      const uint32_t k1 = local[e] >> 2;
      s.d = across[size_t(f0) * 3 + k0];
      s.wing[2] = wing(f1, next3(k1));
      s.wing[3] = wing(f1, prev3(k1));
    } else {
      s.d = kNone;
      s.wing[2] = s.wing[3] = kNone;
    }
    if (creases || f1 == kNone) finishStencil(level, e, &s);
  }
}

void Hierarchy::finishStencil(int level, uint32_t e, OddStencil* s) const {
  const Level& L = levels_[level];
  if (!L.crease.empty()) {
    s->creaseA = L.creaseDegree[s->a] > 0;
    s->creaseB = L.creaseDegree[s->b] > 0;
    if (L.crease[e]) {
      s->crease = true;
      s->before = creaseOther(level, s->a, s->b);
      s->after = creaseOther(level, s->b, s->a);
    }
  }
  if (L.edges[e].face[1] == kNone) {
    s->boundary = true;
    s->before = boundaryPredecessor(level, s->a);
    s->after = boundarySuccessor(level, s->b);
  }
}

int Hierarchy::edgeChildren(int level, uint32_t e, uint32_t out[4]) const {
  if (levels_[level].childEdges.empty()) return 0;  // above a faces-only level
  const auto& c = levels_[level].childEdges[e];
  int n = 0;
  for (uint32_t x : c)
    if (x != kNone) out[n++] = x;
  return n;
}

size_t Hierarchy::memoryBytes() const {
  size_t bytes = 0;
  for (const Level& L : levels_)
    bytes += L.faces.capacity() * sizeof(Triangle) + L.edges.capacity() * sizeof(Edge) + L.faceEdges.capacity() * 12 +
             L.startCorner.capacity() * 4 + L.childEdges.capacity() * 16 + L.parentEdge.capacity() * 4;
  return bytes;
}

std::vector<Vec3> midpointPositions(const Hierarchy& h, const std::vector<Vec3>& base) {
  std::vector<Vec3> p(h.vertexCount(h.levels()));
  std::copy(base.begin(), base.begin() + std::min<size_t>(base.size(), p.size()), p.begin());
  for (int j = 0; j < h.levels(); ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const Edge& edge = h.edge(j, e);
      p[h.oddVertex(j, e)] = 0.5 * (p[edge.vertex[0]] + p[edge.vertex[1]]);
    }
  return p;
}

}  // namespace patchwave
