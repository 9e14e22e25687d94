#include "coding_test_data.h"

#include <cassert>
#include <cmath>
#include <random>

namespace patchwave::test {

TriMesh octahedron() {
  TriMesh m;
  m.positions = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

Hierarchy hierarchyOf(const TriMesh& base, int levels) {
  auto h = Hierarchy::build(uint32_t(base.positions.size()), base.triangles, levels);
  assert(h.ok());
  return std::move(h).value();
}

std::vector<Vec3> randomDetails(const Hierarchy& h, Shape shape, double scale, uint32_t seed, double decay,
                                double normalGain) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::exponential_distribution<double> expo(1.0);
  std::uniform_int_distribution<int> coin(0, 1);
  std::vector<Vec3> d(coefficientCount(h));
  for (uint32_t k = 0; k < d.size(); ++k) {
    const double s = scale * std::pow(decay, coefficientLevel(h, k));
    for (int c = 0; c < 3; ++c) {
      const double x = shape == Shape::kGauss ? gauss(rng) : (coin(rng) ? 1 : -1) * expo(rng);
      d[k][c] = x * s * (c == 0 ? normalGain : 1.0);
    }
  }
  return d;
}

std::vector<Vec3> spikeDetails(const Hierarchy& h, uint32_t k, const Vec3& value) {
  std::vector<Vec3> d(coefficientCount(h), Vec3::Zero());
  d[k] = value;
  return d;
}

namespace {
Vec3 bumpy(const Vec3& p) {
  const Vec3 u = p.normalized();
  const double r = 1.0 + 0.08 * std::sin(5 * u.x()) * std::cos(4 * u.y()) + 0.03 * std::sin(11 * u.z() + 2 * u.x()) +
                   0.01 * std::cos(23 * u.y() - 7 * u.z());
  return r * u;
}
}  // namespace

std::vector<Vec3> surfaceDetails(const Hierarchy& h, const std::vector<Vec3>& base) {
  const int L = h.levels();
  std::vector<Vec3> p(h.vertexCount(L));
  for (uint32_t v = 0; v < h.vertexCount(0); ++v) p[v] = bumpy(base[v]);
  std::vector<Vec3> d(coefficientCount(h));
  const uint32_t v0 = h.vertexCount(0);
  for (int j = 0; j < L; ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const Edge& edge = h.edge(j, e);
      const Vec3& a = p[edge.vertex[0]];
      const Vec3& b = p[edge.vertex[1]];
      const uint32_t v = h.oddVertex(j, e);
      // The fine vertex: the surface point in the direction of the edge midpoint.
      p[v] = bumpy(0.5 * (a + b));
      const Vec3 pred = 0.5 * (a + b);
      const Vec3 t1 = (b - a).normalized();
      Vec3 n = pred.normalized();
      n = (n - n.dot(t1) * t1).normalized();
      const Vec3 t2 = n.cross(t1);
      const Vec3 delta = p[v] - pred;
      d[v - v0] = Vec3(delta.dot(n), delta.dot(t1), delta.dot(t2));
    }
  return d;
}

double squaredError(const Hierarchy& h, const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double sum = 0;
  for (uint32_t k = 0; k < a.size(); ++k) sum += std::ldexp((a[k] - b[k]).squaredNorm(), -2 * coefficientLevel(h, k));
  return sum;
}

}  // namespace patchwave::test
