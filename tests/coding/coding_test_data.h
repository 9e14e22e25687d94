// Hierarchies and synthetic wavelet details for the coding tests and the benchmark.
#pragma once

#include <cstdint>
#include <vector>

#include "coding/coding.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/mesh.h"

namespace patchwave::test {

TriMesh octahedron();  // 6 V, 8 F, closed
Hierarchy hierarchyOf(const TriMesh& base, int levels);

enum class Shape { kLaplace, kGauss };
// Independent details with magnitudes decaying by `decay` per level (0.5: 2^-j), the
// normal `normalGain` times larger than the tangents.
std::vector<Vec3> randomDetails(const Hierarchy& h, Shape shape, double scale, uint32_t seed, double decay = 0.5,
                                double normalGain = 4.0);
// All zero but one coefficient.
std::vector<Vec3> spikeDetails(const Hierarchy& h, uint32_t k, const Vec3& value);
// Details of a bumpy closed surface (radius 1 + bumps over the unit sphere, the base
// projected onto it) against midpoint prediction, in a frame (edge normal, edge direction,
// their cross product): spatially correlated like real remeshes.
std::vector<Vec3> surfaceDetails(const Hierarchy& h, const std::vector<Vec3>& basePositions);

// Sum over coefficients of squared world-unit differences times 4^-level: the area a
// detail moves, as the zerotree encoder's error estimate weighs them.
double squaredError(const Hierarchy& h, const std::vector<Vec3>& a, const std::vector<Vec3>& b);

}  // namespace patchwave::test
