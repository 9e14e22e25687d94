// Connectivity statistics of a triangle mesh, as `patchwave info` prints them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "patchwave/mesh.h"

namespace patchwave {

struct TopologyStats {
  size_t vertices = 0, faces = 0, edges = 0;
  size_t unreferencedVertices = 0;
  size_t degenerateFaces = 0;  // a repeated vertex index
  size_t boundaryEdges = 0, boundaryLoops = 0;
  size_t components = 0;              // connected through shared vertices
  size_t nonManifoldEdges = 0;        // edges with more than two faces
  size_t nonManifoldVertices = 0;     // vertices whose faces form more than one fan
  size_t misorientedEdges = 0;        // interior edges whose two faces run the same way
  long long eulerCharacteristic = 0;  // V - E + F over referenced vertices
  // Total genus from chi = 2c - 2g - b; meaningful only for a manifold mesh.
  long long genus = 0;

  bool manifold() const { return nonManifoldEdges == 0 && nonManifoldVertices == 0; }
  bool consistentlyOriented() const { return misorientedEdges == 0; }
};

// Faces naming a vertex out of range are counted as degenerate and otherwise ignored.
TopologyStats analyzeTopology(const TriMesh& mesh);

}  // namespace patchwave
