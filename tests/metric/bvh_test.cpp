#include "metric/bvh.h"

#include <random>

#include <catch2/catch.hpp>

#include "metric/closest_point.h"
#include "support/test_meshes.h"

using patchwave::TriMesh;
using patchwave::Vec3;
using patchwave::metric::NearestHit;
using patchwave::metric::TriangleBvh;

namespace {

double bruteForce(const TriMesh& mesh, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    best = std::min(best, patchwave::metric::squaredDistanceToTriangle(p, mesh.positions[t[0]], mesh.positions[t[1]],
                                                                       mesh.positions[t[2]]));
  }
  return best;
}

// The hit must be self-consistent: its point lies on its face at its distance.
void checkHit(const TriMesh& mesh, const Vec3& p, const NearestHit& hit) {
  REQUIRE(hit.face < mesh.faceCount());
  const auto& t = mesh.triangles[hit.face];
  const Vec3 q =
      patchwave::metric::closestPointOnTriangle(p, mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
  CHECK((q - hit.point).norm() < 1e-12);
  CHECK((hit.point - p).squaredNorm() == Approx(hit.squaredDistance).epsilon(1e-12).margin(1e-15));
}

}  // namespace

TEST_CASE("bvh: nearest equals brute force, with or without a hint") {
  const TriMesh mesh = patchwave::test::shuffled(patchwave::test::torus(48, 24), 3);
  const TriangleBvh bvh(mesh);
  CHECK(bvh.faceCount() == mesh.faceCount());
  CHECK(bvh.nodeCount() <= 2 * mesh.faceCount() - 1);
  CHECK(bvh.depth() < 40);

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  std::uniform_int_distribution<uint32_t> anyFace(0, uint32_t(mesh.faceCount() - 1));
  for (int i = 0; i < 2000; ++i) {
    // Half the points far out, half near the surface where pruning matters most.
    Vec3 p(u(rng), u(rng), 0.4 * u(rng));
    if (i % 2) p *= 3;
    const double expected = bruteForce(mesh, p);
    const NearestHit plain = bvh.nearest(p);
    REQUIRE(plain.squaredDistance == Approx(expected).epsilon(1e-12).margin(1e-15));
    checkHit(mesh, p, plain);
    const NearestHit hinted = bvh.nearest(p, anyFace(rng));
    REQUIRE(hinted.squaredDistance == Approx(expected).epsilon(1e-12).margin(1e-15));
    checkHit(mesh, p, hinted);
    const NearestHit exact = bvh.nearest(p, plain.face);
    REQUIRE(exact.squaredDistance == Approx(expected).epsilon(1e-12).margin(1e-15));
  }
}

TEST_CASE("bvh: points on the surface are at distance zero") {
  const TriMesh mesh = patchwave::test::uvSphere(20, 40);
  const TriangleBvh bvh(mesh);
  for (size_t f = 0; f < mesh.faceCount(); f += 7) {
    const auto& t = mesh.triangles[f];
    const Vec3 p = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    REQUIRE(bvh.nearest(p).squaredDistance < 1e-30);
  }
}

TEST_CASE("bvh: coincident triangles and equal centroids still build a shallow tree") {
  TriMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  mesh.triangles.assign(1000, {0, 1, 2});
  const TriangleBvh bvh(mesh);
  CHECK(bvh.depth() <= 10);
  const NearestHit hit = bvh.nearest(Vec3(0.2, 0.2, 3));
  CHECK(hit.squaredDistance == Approx(9.0));
  CHECK(hit.face < 1000);
}

TEST_CASE("bvh: an empty mesh finds nothing") {
  const TriangleBvh bvh(TriMesh{});
  const NearestHit hit = bvh.nearest(Vec3(0, 0, 0));
  CHECK(hit.face == patchwave::kNone);
  CHECK(std::isinf(hit.squaredDistance));
}
