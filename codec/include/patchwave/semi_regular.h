// Semi-regular meshes: a base mesh refined L times by 1-to-4 splits, stored in the
// implicit numbering of hierarchy.h, and the detection of that structure in a mesh that
// has it in some other vertex and face order.
#pragma once

#include <array>
#include <vector>

#include "patchwave/mesh.h"
#include "patchwave/status.h"

namespace patchwave {

struct SemiRegularMesh {
  uint32_t baseVertexCount = 0;
  std::vector<Triangle> baseFaces;  // vertices 0 .. baseVertexCount-1
  int levels = 0;
  std::vector<Vec3> positions;  // V_L positions in the implicit numbering
  // For a detected mesh: implicit vertex index -> vertex index in the input mesh.
  std::vector<uint32_t> inputIndex;
  // Base edges along sharp creases (pairs of base vertices), for a remesh that kept them.
  std::vector<std::array<uint32_t, 2>> creaseEdges;
};

// Finds how many times `mesh` is a 1-to-4 split of a coarser mesh (at most `maxLevels`)
// and returns it in the implicit numbering. A mesh with no such structure comes back
// with levels == 0 and itself as the base. Fails if the mesh is not a manifold,
// consistently oriented triangle mesh without unreferenced vertices.
StatusOr<SemiRegularMesh> detectSubdivision(const TriMesh& mesh, int maxLevels = kMaxLevels);

// The same semi-regular mesh over another numbering of its base: `baseFaces` are the
// base's faces in a new order and rotation over new vertex ids, `baseVertexToOld` maps
// each new base vertex to the old one. Used when a base coder (Draco) reorders the base.
// inputIndex of the result still refers to the original input.
StatusOr<SemiRegularMesh> renumberOntoBase(const SemiRegularMesh& sr, uint32_t baseVertexCount,
                                           const std::vector<Triangle>& baseFaces,
                                           const std::vector<uint32_t>& baseVertexToOld);

// The finest level as a plain mesh (vertices in implicit order, faces 4f+k order).
StatusOr<TriMesh> toTriMesh(const SemiRegularMesh& sr);

}  // namespace patchwave
