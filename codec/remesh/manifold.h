// Cleaning's connectivity repairs (manifold.cpp): non-manifold edges cut into sheets,
// orientation made consistent (cut where it cannot be), vertices split into their fans.
// Private to the remesher: cleanMesh (remesh.h) calls it and reports what it did.
#pragma once

#include <cstddef>

#include "patchwave/mesh.h"

namespace patchwave::remeshing {

struct ManifoldRepair {
  size_t nonManifoldEdges = 0;  // edges of more than two faces, cut into sheets
  size_t separatedFaces = 0;    // faces of those edges that pair with none there
  size_t sheetCuts = 0;         // further edges cut because two sheets met around a vertex
  size_t orientationCuts = 0;   // edges whose two faces could not agree (Moebius-like)
  size_t splitVertices = 0;     // vertices given one copy per fan
  size_t addedVertices = 0;     // the copies
  size_t reorientedFaces = 0;   // turned to agree with their component

  bool changedConnectivity() const { return addedVertices > 0; }
};

// Makes `mesh` manifold and consistently oriented. `mesh` has no degenerate or duplicate
// faces. Faces stay in their order and keep their vertices where nothing is repaired;
// copies of split vertices are appended (at the same positions).
//   1. Per edge, the faces that stay joined across it: both of a two-face edge; on an
//      edge of more faces, pairs of angular neighbours that run opposite ways around a
//      wedge between them (the inside of a solid first), the rest alone.
//   2. Orientation spreads face to face over those joins from one seed per component
//      (which keeps the orientation most of its faces had); a join whose faces cannot
//      agree is cut.
//   3. Each vertex gets one copy per fan of joined faces around it. Where two sheets
//      still share an edge through a fan that closes around elsewhere, one is cut free
//      at that vertex, and fans are found again.
ManifoldRepair repairManifold(TriMesh* mesh);

}  // namespace patchwave::remeshing
