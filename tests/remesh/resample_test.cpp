#include <catch2/catch.hpp>

#include <cmath>
#include <utility>

#include "metric/bvh.h"
#include "patchwave/topology.h"
#include "remesh/remesh_internal.h"
#include "support/test_meshes.h"

using namespace patchwave;
using remeshing::BaseMesh;

namespace {

double distanceToSurface(const metric::TriangleBvh& bvh, const Vec3& p) {
  return std::sqrt(bvh.nearest(p).squaredDistance);
}

}  // namespace

TEST_CASE("resample: new vertices lie on the input surface, base vertices are kept") {
  const TriMesh sphere = test::uvSphere(32, 64);
  const BaseMesh base = remeshing::decimate(sphere, 80);
  RemeshReport report;
  auto sr = remeshing::resample(sphere, base, 3, {}, &report);
  REQUIRE(sr.ok());
  CHECK(sr->levels == 3);
  CHECK(sr->baseVertexCount == base.inputVertex.size());
  for (uint32_t i = 0; i < sr->baseVertexCount; ++i) CHECK(sr->positions[i] == sphere.positions[base.inputVertex[i]]);
  const metric::TriangleBvh bvh(sphere);
  size_t off = 0;
  for (const Vec3& p : sr->positions) off += distanceToSurface(bvh, p) > 1e-9;
  // Only midpoint fallbacks may leave the surface.
  CHECK(off <= report.midpoint);
  CHECK(report.pierced + report.closestPoint + report.relaxed + report.smoothed + report.midpoint +
            report.boundaryCurve ==
        sr->positions.size() - sr->baseVertexCount);
  CHECK(report.pierced > 0.9 * double(sr->positions.size() - sr->baseVertexCount));
}

TEST_CASE("resample: boundary odd vertices lie on the input's boundary curves") {
  TriMesh grid = test::grid(16);
  for (Vec3& p : grid.positions) p.z() = 0.2 * std::sin(3 * p.x()) * std::cos(2 * p.y());  // not flat
  const BaseMesh base = remeshing::decimate(grid, 40);
  RemeshReport report;
  auto sr = remeshing::resample(grid, base, 3, {}, &report);
  REQUIRE(sr.ok());
  CHECK(report.boundaryCurve > 0);
  auto tri = toTriMesh(*sr);
  REQUIRE(tri.ok());
  const TopologyStats s = analyzeTopology(*tri);
  CHECK(s.boundaryLoops == 1);
  // Every boundary vertex of the remesh lies on the square's boundary (x or y is 0 or 1).
  auto h = Hierarchy::build(sr->baseVertexCount, sr->baseFaces, sr->levels);
  REQUIRE(h.ok());
  for (uint32_t e = 0; e < h->edgeCount(3); ++e) {
    const Edge& edge = h->edge(3, e);
    if (!edge.isBoundary()) continue;
    for (uint32_t v : edge.vertex) {
      const Vec3& p = sr->positions[v];
      const double d = std::min({std::abs(p.x()), std::abs(p.x() - 1), std::abs(p.y()), std::abs(p.y() - 1)});
      CHECK(d < 1e-12);
    }
  }
}

TEST_CASE("resample: no face turns against the input's normal") {
  const TriMesh torus = test::torus(48, 24);
  const BaseMesh base = remeshing::decimate(torus, 150);
  auto sr = remeshing::resample(torus, base, 3, {}, nullptr);
  REQUIRE(sr.ok());
  auto h = Hierarchy::build(sr->baseVertexCount, sr->baseFaces, sr->levels);
  REQUIRE(h.ok());
  // Every face of every level against the exact torus normal at its centroid, oriented
  // as the input's faces are.
  auto exactNormal = [](const Vec3& x) {
    const Vec3 ring = Vec3(x.x(), x.y(), 0).normalized();  // major radius 1
    return Vec3((x - ring).normalized());
  };
  auto faceNormal = [](const std::vector<Vec3>& p, const Triangle& c) {
    return Vec3((p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]));
  };
  const Triangle& t0 = torus.triangles[0];
  const double orientation =
      faceNormal(torus.positions, t0)
                  .dot(exactNormal((torus.positions[t0[0]] + torus.positions[t0[1]] + torus.positions[t0[2]]) / 3.0)) >
              0
          ? 1.0
          : -1.0;
  const auto& p = sr->positions;
  size_t flipped = 0;
  for (int j = 0; j <= 3; ++j)
    for (const Triangle& c : h->faces(j))
      flipped += !(orientation * faceNormal(p, c).dot(exactNormal((p[c[0]] + p[c[1]] + p[c[2]]) / 3.0)) > 0);
  CHECK(flipped == 0);
}

TEST_CASE("resample: slivers of a flattened sphere are relaxed, details stay normal") {
  // Piercing alone leaves angles of 0.03 degrees on this ellipsoid (axes 1, 1, 0.25):
  // where the base's faces turn fast, predictions crowd their neighbours.
  TriMesh ellipsoid = test::uvSphere(48, 96);
  for (Vec3& p : ellipsoid.positions) p.z() *= 0.25;
  const BaseMesh base = remeshing::decimate(ellipsoid, 120);
  RemeshReport report;
  auto sr = remeshing::resample(ellipsoid, base, 3, {}, &report);
  REQUIRE(sr.ok());
  REQUIRE(measureRemesh(ellipsoid, *sr, 1, &report).ok());
  CHECK(report.smoothed > 0);
  CHECK(report.minAngleDegrees > 2.0);
  CHECK(report.sliverShare < 5e-3);
  CHECK(report.flippedVsInput == 0);
  CHECK(report.details.overall.normalShare() > 0.95);
  CHECK(report.distance.psnr > 70);
  // Smoothed vertices are back on the input.
  const metric::TriangleBvh bvh(ellipsoid);
  size_t off = 0;
  for (const Vec3& p : sr->positions) off += distanceToSurface(bvh, p) > 1e-9;
  CHECK(off <= report.midpoint);
}

TEST_CASE("resample: a wavy open sheet keeps its boundary and gets no slivers") {
  TriMesh grid = test::grid(40);
  for (Vec3& p : grid.positions) p.z() = 0.3 * std::sin(8 * p.x()) * std::cos(6 * p.y());
  const BaseMesh base = remeshing::decimate(grid, 60);
  RemeshReport report;
  auto sr = remeshing::resample(grid, base, 3, {}, &report);
  REQUIRE(sr.ok());
  REQUIRE(measureRemesh(grid, *sr, 1, &report).ok());
  CHECK(report.minAngleDegrees > 2.0);  // 0.66 degrees from piercing alone
  CHECK(report.flippedVsInput == 0);
  CHECK(report.outputTopology.boundaryLoops == 1);
}

TEST_CASE("resample: no face of a thin plate is flipped against the input under it") {
  // Spheres flattened to plates 0.2 and 0.04 thick. The passes that judge a face by the
  // input's normals at its corners left 1 and 20 faces flipped by RemeshReport's test
  // (the normal at the input point nearest the centroid); the unfolding judges by that
  // very test.
  for (const auto& [squash, baseFaces] : {std::pair{0.1, size_t(60)}, std::pair{0.02, size_t(120)}}) {
    TriMesh plate = test::uvSphere(48, 96);
    for (Vec3& p : plate.positions) p.z() *= squash;
    const BaseMesh base = remeshing::decimate(plate, baseFaces);
    RemeshReport report;
    auto sr = remeshing::resample(plate, base, 3, {}, &report);
    REQUIRE(sr.ok());
    REQUIRE(measureRemesh(plate, *sr, 1, &report, 0).ok());  // judged without creases, as resampled
    CAPTURE(squash, baseFaces);
    CHECK(report.flippedVsInput == 0);
    CHECK(report.outputTopology.genus == 0);
    CHECK(report.distance.psnr > 70);
  }
}
