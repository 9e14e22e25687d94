#include "metric/closest_point.h"

#include <random>

#include <catch2/catch.hpp>

using patchwave::Vec3;
using patchwave::metric::closestPointOnSegment;
using patchwave::metric::closestPointOnTriangle;
using patchwave::metric::squaredDistanceToTriangle;

namespace {

// An independent answer: the projection onto the plane when it falls inside the
// triangle, else the nearest of the three edges.
double referenceSquaredDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const Vec3 q = p - n * (n.dot(p - a) / n.squaredNorm());
  const double area = n.norm();
  const double wa = (b - q).cross(c - q).dot(n) / (area * area);
  const double wb = (c - q).cross(a - q).dot(n) / (area * area);
  const double wc = 1 - wa - wb;
  if (wa >= 0 && wb >= 0 && wc >= 0) return (q - p).squaredNorm();
  return std::min({(closestPointOnSegment(p, a, b) - p).squaredNorm(),
                   (closestPointOnSegment(p, b, c) - p).squaredNorm(),
                   (closestPointOnSegment(p, c, a) - p).squaredNorm()});
}

bool near(const Vec3& x, const Vec3& y) { return (x - y).norm() < 1e-14; }

}  // namespace

TEST_CASE("closest point: every Voronoi region of a right triangle") {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  CHECK(near(closestPointOnTriangle(Vec3(0.2, 0.3, 1), a, b, c), Vec3(0.2, 0.3, 0)));   // face
  CHECK(near(closestPointOnTriangle(Vec3(0.2, 0.3, -2), a, b, c), Vec3(0.2, 0.3, 0)));  // back
  CHECK(near(closestPointOnTriangle(Vec3(-1, -1, 0.5), a, b, c), a));
  CHECK(near(closestPointOnTriangle(Vec3(2, -0.5, 0.3), a, b, c), b));
  CHECK(near(closestPointOnTriangle(Vec3(-0.5, 3, 0), a, b, c), c));
  CHECK(near(closestPointOnTriangle(Vec3(0.5, -1, 1), a, b, c), Vec3(0.5, 0, 0)));     // ab
  CHECK(near(closestPointOnTriangle(Vec3(-1, 0.25, -1), a, b, c), Vec3(0, 0.25, 0)));  // ca
  CHECK(near(closestPointOnTriangle(Vec3(1, 1, 0), a, b, c), Vec3(0.5, 0.5, 0)));      // bc
  CHECK(near(closestPointOnTriangle(Vec3(0.25, 0.25, 0), a, b, c), Vec3(0.25, 0.25, 0)));
}

TEST_CASE("closest point: random triangles agree with projection-or-edges") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto random = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 a = random(), b = random(), c = random(), p = 2 * random();
    if ((b - a).cross(c - a).norm() < 1e-3) continue;  // the reference is unstable there
    const double expected = referenceSquaredDistance(p, a, b, c);
    const double got = squaredDistanceToTriangle(p, a, b, c);
    REQUIRE(got == Approx(expected).epsilon(1e-9).margin(1e-13));
    ++checked;
  }
  CHECK(checked > 19000);
}

TEST_CASE("closest point: the result lies on the triangle and no sample is closer") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 a(0.1, -0.3, 0.2), b(0.9, 0.2, -0.1), c(-0.4, 0.7, 0.5);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const Vec3 q = closestPointOnTriangle(p, a, b, c);
    // On the plane, with nonnegative barycentric coordinates.
    const Vec3 n = (b - a).cross(c - a);
    REQUIRE(std::abs(n.normalized().dot(q - a)) < 1e-14);
    const double d = (q - p).squaredNorm();
    for (int s = 0; s <= 20; ++s)
      for (int t = 0; s + t <= 20; ++t) {
        const Vec3 x = a + (s / 20.0) * (b - a) + (t / 20.0) * (c - a);
        REQUIRE(d <= (x - p).squaredNorm() + 1e-14);
      }
  }
}

TEST_CASE("closest point: degenerate triangles are their edges") {
  const Vec3 p(3, 1, 0);
  SECTION("three equal corners") {
    const Vec3 a(1, 2, 3);
    CHECK(near(closestPointOnTriangle(p, a, a, a), a));
  }
  SECTION("collinear corners") {
    const Vec3 a(0, 0, 0), b(1, 0, 0), c(2, 0, 0);
    CHECK(near(closestPointOnTriangle(p, a, b, c), c));
    CHECK(near(closestPointOnTriangle(Vec3(0.5, 1, 0), a, c, b), Vec3(0.5, 0, 0)));
    CHECK(near(closestPointOnTriangle(Vec3(-1, 0, 2), b, c, a), a));
  }
  SECTION("two equal corners") {
    const Vec3 a(0, 0, 0), c(0, 2, 0);
    for (const Vec3& q : {Vec3(1, 1, 1), Vec3(0, -1, 0), Vec3(0, 5, 0)}) {
      const Vec3 expected = closestPointOnSegment(q, a, c);
      CHECK(near(closestPointOnTriangle(q, a, a, c), expected));
      CHECK(near(closestPointOnTriangle(q, a, c, a), expected));
      CHECK(near(closestPointOnTriangle(q, c, a, a), expected));
    }
  }
  SECTION("nearly collinear corners stay finite and close to the segments") {
    const Vec3 a(0, 0, 0), b(1, 1e-13, 0), c(2, 0, 0);
    const Vec3 q = closestPointOnTriangle(Vec3(1, 5, 0), a, b, c);
    REQUIRE(q.allFinite());
    CHECK((q - Vec3(1, 0, 0)).norm() < 1e-12);
  }
}

TEST_CASE("closest point: segments") {
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  CHECK(near(closestPointOnSegment(Vec3(1, 1, 0), a, b), Vec3(1, 0, 0)));
  CHECK(near(closestPointOnSegment(Vec3(-1, 1, 0), a, b), a));
  CHECK(near(closestPointOnSegment(Vec3(3, 1, 0), a, b), b));
  CHECK(near(closestPointOnSegment(Vec3(3, 1, 0), a, a), a));
}
