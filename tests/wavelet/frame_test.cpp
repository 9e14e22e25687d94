#include <catch2/catch.hpp>

#include <cmath>

#include "wavelet/transform.h"
#include "wavelet_test_util.h"

using namespace patchwave;
using namespace patchwave::wavelet_test;

TEST_CASE("local frames are orthonormal, right-handed, outward and along the edge", "[wavelet][frame]") {
  for (const TriMesh& base : {test::icosahedron(), test::grid(3), test::torus(5, 4)}) {
    const Hierarchy h = buildOf(base, 3);
    const std::vector<Vec3> p = perturbed(h, base, 0.003, 7);
    size_t checked = 0;
    for (int j = 0; j < 3; ++j)
      for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
        const Frame f = localFrame(h, j, e, p.data());
        const Edge& edge = h.edge(j, e);
        CHECK(std::abs(f.normal.norm() - 1) <= 1e-14);
        CHECK(std::abs(f.tangent.norm() - 1) <= 1e-14);
        CHECK(std::abs(f.bitangent.norm() - 1) <= 1e-14);
        CHECK(std::abs(f.normal.dot(f.tangent)) <= 1e-14);
        CHECK((f.normal.cross(f.tangent) - f.bitangent).norm() <= 1e-14);
        // The normal is between the two face normals, the tangent along a -> b.
        const Vec3& a = p[edge.vertex[0]];
        const Vec3& b = p[edge.vertex[1]];
        for (uint32_t face : edge.face) {
          if (face == kNone) continue;
          const Triangle& t = h.faces(j)[face];
          const Vec3 n = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalized();
          CHECK(f.normal.dot(n) > 0.5);
        }
        CHECK(f.tangent.dot(b - a) > 0.99 * (b - a).norm());
        ++checked;
      }
    CHECK(checked > 500);
  }
}

TEST_CASE("on a plane the frame is the plane's normal and the edge direction", "[wavelet][frame]") {
  const TriMesh base = test::grid(2);
  const Hierarchy h = buildOf(base, 1);
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    const Frame f = localFrame(h, 0, e, base.positions.data());
    const Edge& edge = h.edge(0, e);
    const Vec3 along = (base.positions[edge.vertex[1]] - base.positions[edge.vertex[0]]).normalized();
    CHECK((f.normal - Vec3::UnitZ()).norm() <= 1e-15);
    CHECK((f.tangent - along).norm() <= 1e-15);
    CHECK((f.bitangent - Vec3::UnitZ().cross(along)).norm() <= 1e-15);
  }
}

TEST_CASE("degenerate neighbourhoods get a deterministic frame", "[wavelet][frame]") {
  // All corners at one point: no normal, no edge direction. The fallback is +z and the
  // global axis least aligned with it.
  const TriMesh tri = wavelet_test::singleTriangle();
  const Hierarchy h = buildOf(tri, 1);
  const std::vector<Vec3> collapsed(3, Vec3(0.25, -1, 3));
  const Frame f = localFrame(h, 0, 0, collapsed.data());
  CHECK(f.normal == Vec3::UnitZ());
  CHECK(f.tangent == Vec3::UnitX());
  CHECK(f.bitangent == Vec3::UnitY());

  // A sheet folded flat onto itself: the two face normals cancel, face[0]'s is taken.
  const TriMesh quad = [] {
    TriMesh m;
    m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 0)};
    m.triangles = {{0, 1, 2}, {1, 0, 3}};
    return m;
  }();
  const Hierarchy hq = buildOf(quad, 1);
  for (uint32_t e = 0; e < hq.edgeCount(0); ++e) {
    if (hq.edge(0, e).isBoundary()) continue;
    const Frame g = localFrame(hq, 0, e, quad.positions.data());
    const Triangle& t = quad.triangles[hq.edge(0, e).face[0]];
    const Vec3 n0 = (quad.positions[t[1]] - quad.positions[t[0]]).cross(quad.positions[t[2]] - quad.positions[t[0]]);
    CHECK((g.normal - n0.normalized()).norm() <= 1e-15);
    CHECK(std::abs(g.normal.norm() - 1) <= 1e-15);
  }

  // An edge along the (fallback) normal, on a face collapsed to a line.
  const std::vector<Vec3> upright = {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 0, 2)};
  const Frame u = localFrame(h, 0, 0, upright.data());
  CHECK(u.normal == Vec3::UnitZ());
  CHECK(u.tangent == Vec3::UnitX());
}

TEST_CASE("toFrame and fromFrame are inverse", "[wavelet][frame]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = buildOf(base, 1);
  const Frame f = localFrame(h, 0, 5, base.positions.data());
  const Vec3 v(0.3, -1.7, 2.25);
  const Vec3 c = toFrame(f, v);
  CHECK(c.x() == Approx(f.normal.dot(v)).margin(1e-15));
  CHECK(c.y() == Approx(f.tangent.dot(v)).margin(1e-15));
  CHECK(c.z() == Approx(f.bitangent.dot(v)).margin(1e-15));
  CHECK((fromFrame(f, c) - v).norm() <= 1e-14);
  CHECK(toFrame(f, f.normal).isApprox(Vec3::UnitX(), 1e-15));
  CHECK(fromFrame(f, Vec3::UnitZ()) == f.bitangent);
}
