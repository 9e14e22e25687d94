// The semi-regular hierarchy, implicit: a base mesh and a level count determine every
// vertex, edge and face of every level, so the decoder rebuilds it without being told.
//
// Numbering (identical on every platform, derived from the base connectivity alone):
// - Level 0 is the base mesh: V_0 vertices, F_0 faces.
// - Edges of level j are numbered by scanning the faces of level j in order, local edges
//   0, 1, 2 of face (v0, v1, v2) being (v0,v1), (v1,v2), (v2,v0); an edge takes the next
//   number where it is first met, and its endpoints in that face's order.
// - The odd vertex of edge e of level j is vertex V_j + e of level j+1; V_{j+1} = V_j + E_j.
//   Vertices of coarser levels keep their index (nested prefix).
// - Face f = (a, b, c) of level j, with odd vertices m0 on (a,b), m1 on (b,c), m2 on (c,a),
//   has children 4f+0 = (a, m0, m2), 4f+1 = (m0, b, m1), 4f+2 = (m2, m1, c) and the
//   central 4f+3 = (m0, m1, m2). The base ancestor of a face of level j is f >> 2j.
//
// The base must be an edge-manifold, vertex-manifold, consistently oriented triangle mesh;
// boundaries and any genus are allowed.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/default_init.h"
#include "patchwave/mesh.h"
#include "patchwave/status.h"

namespace patchwave {

// An edge of one level: endpoints in the order of face[0], and its one or two faces.
struct Edge {
  std::array<uint32_t, 2> vertex;
  std::array<uint32_t, 2> face;  // face[1] == kNone on a boundary
  bool isBoundary() const { return face[1] == kNone; }
};

// The neighbours an interpolating predictor of an odd vertex may use, all at the coarser
// level j. For edge (a, b) with incident faces (a, b, c) and (b, a, d):
//   wing[0] lies across edge (a, c), wing[1] across (b, c), wing[2] across (a, d),
//   wing[3] across (b, d); kNone where the face beyond does not exist.
// On a boundary edge, d and the wings 2, 3 are kNone, and `before` / `after` are the
// boundary neighbours of a and b along the boundary curve (before, a, b, after), the
// support of the four-point rule.
// Creases (markCreases): a crease edge takes the four-point rule along its chain, like a
// boundary edge, with `before` / `after` its chain neighbours (kNone at a corner, where
// the chain ends or meets others); a wing across a crease edge is kNone (the predictor
// reflects it); an endpoint on a crease (creaseA / creaseB) never takes a modified
// stencil, whose ring would mix both sides.
struct OddStencil {
  uint32_t a, b, c, d;
  std::array<uint32_t, 4> wing;
  uint32_t before = kNone, after = kNone;
  bool boundary = false;
  bool crease = false;
  bool creaseA = false, creaseB = false;
};

// What the finest level of a hierarchy holds. A decoder synthesises no level beyond the
// finest and codes no detail on its edges, so it needs that level's faces only: its edges
// are two thirds of the build's time and memory (horse: 3.8 -> 1.2 ms). A faces-only
// level has no edges (edgeCount 0), rings or creases: only vertexCount, faceCount and
// faces may be asked of it, and edgeChildren of the level above it gives no children.
enum class FinestLevel : uint8_t { kComplete, kFacesOnly };

class Hierarchy {
 public:
  // Builds every level's connectivity from the base. Fails with a message naming the
  // first offending face, edge or vertex if the base is not a valid manifold.
  static StatusOr<Hierarchy> build(uint32_t baseVertexCount, const std::vector<Triangle>& baseFaces, int levels,
                                   FinestLevel finest = FinestLevel::kComplete);

  int levels() const { return int(levels_.size()) - 1; }
  uint32_t vertexCount(int level) const { return levels_[level].vertexCount; }
  uint32_t faceCount(int level) const { return uint32_t(levels_[level].faces.size()); }
  uint32_t edgeCount(int level) const { return uint32_t(levels_[level].edges.size()); }

  const std::vector<Triangle>& faces(int level) const { return levels_[level].faces; }
  const Edge& edge(int level, uint32_t e) const { return levels_[level].edges[e]; }
  // Edges of face f: local edge k joins vertex k and vertex k+1 (mod 3).
  const std::array<uint32_t, 3>& faceEdges(int level, uint32_t f) const { return levels_[level].faceEdges[f]; }

  // The odd vertex that edge e of level j inserts into level j+1.
  uint32_t oddVertex(int level, uint32_t e) const { return levels_[level].vertexCount + e; }
  // The level at which vertex v appears (0 for base vertices).
  int vertexLevel(uint32_t v) const;
  // The edge of level `vertexLevel(v) - 1` whose odd vertex is v (v not a base vertex).
  uint32_t edgeOfOddVertex(uint32_t v) const { return v - vertexCount(vertexLevel(v) - 1); }
  static uint32_t baseAncestor(int level, uint32_t face) { return face >> (2 * level); }

  // Predictor neighbourhood of the odd vertex of edge e of level j.
  OddStencil stencil(int level, uint32_t e) const;
  // stencil(level, e) of every edge of a level, in edge order (out resized to
  // edgeCount(level)). It finds each face's neighbours once for all its edges, where
  // stencil() walks to them from every edge: synthesis needs every stencil of a level,
  // and that walk was a tenth of a full decode.
  void levelStencils(int level, UninitializedVector<OddStencil>* out) const;

  // Sharp creases: `baseEdge` holds a flag per base edge (edgeCount(0) entries). Both
  // halves of a crease edge are crease edges of the next level, so creases follow their
  // base edges at every level. Fails on a wrong size or a boundary edge marked.
  Status markCreases(const std::vector<uint8_t>& baseEdge);
  bool hasCreases() const { return !levels_[0].crease.empty(); }
  bool isCrease(int level, uint32_t e) const { return hasCreases() && levels_[level].crease[e]; }
  // Crease edges at vertex v of a level (0 when it is on none).
  uint32_t creaseDegree(int level, uint32_t v) const { return hasCreases() ? levels_[level].creaseDegree[v] : 0; }

  // One-ring of vertex v at a level, counter-clockwise for an outward orientation; on a
  // boundary it runs from one boundary neighbour to the other. Writes up to `capacity`
  // neighbours and returns the valence (which may exceed capacity). Allocation-free.
  size_t oneRing(int level, uint32_t v, uint32_t* out, size_t capacity, bool* onBoundary = nullptr) const;
  // The face opposite `fromFace` across edge e of a level (kNone on a boundary).
  uint32_t otherFace(int level, uint32_t e, uint32_t fromFace) const;
  // The vertex of `face` that is not on edge e.
  uint32_t oppositeVertex(int level, uint32_t e, uint32_t face) const;

  // Zerotree (PGC) edge tree: the children at level j+1 of edge e of level j are its two
  // halves (at vertex[0] first) and, in face[0] then face[1], the edge of the central
  // child face parallel to e. Returns the count (4, or 3 on a boundary); j < levels().
  int edgeChildren(int level, uint32_t e, uint32_t out[4]) const;
  // Inverse of edgeChildren for an edge of level j >= 1.
  uint32_t edgeParent(int level, uint32_t e) const { return levels_[level].parentEdge[e]; }

  // Memory held, in bytes (for reports).
  size_t memoryBytes() const;

 private:
  struct Level {
    uint32_t vertexCount = 0;
    std::vector<Triangle> faces;
    std::vector<Edge> edges;
    std::vector<std::array<uint32_t, 3>> faceEdges;
    // Per vertex, a corner (face * 3 + k) where it starts its ring; on a boundary the
    // corner whose local edge k leaves the vertex along the boundary. kNone: unreferenced.
    std::vector<uint32_t> startCorner;
    std::vector<std::array<uint32_t, 4>> childEdges;  // for j < L; kNone-padded
    std::vector<uint32_t> parentEdge;                 // for j >= 1
    // Creases (empty without): per edge a flag; per vertex its crease edges' count and,
    // when that is two, the two vertices they lead to.
    std::vector<uint8_t> crease;
    std::vector<uint32_t> creaseDegree;
    std::vector<std::array<uint32_t, 2>> creaseNext;
  };

  static Status buildBase(uint32_t vertexCount, const std::vector<Triangle>& faces, Level* out);
  static void refine(Level& coarse, Level* fine);  // also fills coarse.childEdges
  static void refineFaces(const Level& coarse, Level* fine);
  uint32_t boundaryPredecessor(int level, uint32_t v) const;
  // The crease and boundary parts of stencil s of edge e (a, b, d and the wings set).
  void finishStencil(int level, uint32_t e, OddStencil* s) const;
  // The chain neighbour of crease vertex v other than w (kNone at a corner).
  uint32_t creaseOther(int level, uint32_t v, uint32_t w) const;
  static void linkCreases(Level* level);
  uint32_t boundarySuccessor(int level, uint32_t v) const;

  std::vector<Level> levels_;
};

// Linear subdivision: the positions of level `levels` with every odd vertex at its edge's
// midpoint, from the base positions. Used to make semi-regular meshes of a given mesh.
std::vector<Vec3> midpointPositions(const Hierarchy& hierarchy, const std::vector<Vec3>& basePositions);

}  // namespace patchwave
