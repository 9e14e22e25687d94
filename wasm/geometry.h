// What a renderer needs from a decoded surface, computed once in C++ so that JavaScript
// only wraps the arrays: float32 positions, area-weighted vertex normals, and the patch
// each vertex belongs to. Portable C++ (the WebAssembly module and the native benchmark
// both compile it, so their timings cover the same work).
#pragma once

#include <cstdint>
#include <vector>

#include "patchwave/mesh.h"

namespace patchwave {

// positions rounded to float32 (round to nearest, as a float PLY writer does).
void floatPositions(const std::vector<Vec3>& positions, std::vector<float>* out);

// Unit vertex normals, each the normalised sum of the cross products of its faces (so
// weighted by face area); (0, 0, 1) where that sum vanishes.
void areaWeightedNormals(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                         std::vector<float>* out);

// Patch of every vertex of level `depth`: the patch of the first face (in face order)
// that uses it, a face of level `depth` inheriting its base face's patch (f >> 2 depth).
// Vertices no face uses get 0.
void vertexPatchIds(const std::vector<Triangle>& faces, int depth, const std::vector<uint16_t>& baseFacePatch,
                    uint32_t vertexCount, std::vector<uint16_t>* out);

}  // namespace patchwave
