// The triangle mesh every stage reads and writes.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include "patchwave/limits.h"

namespace patchwave {

using Vec3 = Eigen::Vector3d;
using Triangle = std::array<uint32_t, 3>;
using Rgb = std::array<uint8_t, 3>;

// Indexed triangle mesh. Positions are double so that analysis followed by synthesis
// reproduces a surface to far below any quantisation step.
struct TriMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;

  size_t vertexCount() const { return positions.size(); }
  size_t faceCount() const { return triangles.size(); }
};

// Axis-aligned bounding box; diagonal() is the "peak" of every PSNR figure.
struct Box3 {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return !(min.x() <= max.x()); }
  double diagonal() const { return empty() ? 0.0 : (max - min).norm(); }
};

Box3 boundingBox(const std::vector<Vec3>& positions);

// Unit vertex normals: the normalised sum of the cross products of each vertex's faces
// (so weighted by face area), summed in double; zero where that sum vanishes.
std::vector<Vec3> vertexNormals(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces);
// Per vertex the sum of its faces' cross products (twice their area times their unit
// normal): vertexNormals before normalising.
std::vector<Vec3> faceNormalSums(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces);

// True when `a`, with its vertex indices mapped through `map` (empty: identity), holds
// the same oriented faces as `b`, in any order and any rotation within a face.
bool sameFaces(const std::vector<Triangle>& a, const std::vector<uint32_t>& map, const std::vector<Triangle>& b);

}  // namespace patchwave
