// The parametrization decimation builds (remesh/parametrization.h): every input vertex
// gets a place on the base, and the inverse map takes it back to where it was.
#include <catch2/catch.hpp>

#include <cmath>

#include "remesh/remesh_internal.h"
#include "support/test_meshes.h"

using namespace patchwave;
using remeshing::BaseMesh;

namespace {

// A bumpy torus, irregular: every vertex but the base's is removed by decimation.
TriMesh bumpyTorus() {
  TriMesh m = test::torus(48, 24);
  for (Vec3& p : m.positions) p *= 1.0 + 0.04 * std::sin(7 * p.x()) * std::cos(5 * p.y());
  return test::shuffled(m, 7);
}

// Input vertex i through its place on the base and back, as the resampler maps points.
double worstRoundTrip(const TriMesh& input, const BaseMesh& base) {
  std::vector<Vec3> basePositions;
  for (const uint32_t v : base.inputVertex) basePositions.push_back(input.positions[v]);
  const remeshing::InputByParameter inverse(input, base.param, basePositions, base.faces);
  double worst = 0;
  uint32_t hint = kNone;
  for (uint32_t i = 0; i < input.positions.size(); ++i) {
    const remeshing::SurfacePoint& s = base.param[i];
    REQUIRE(s.face < base.faces.size());
    REQUIRE(s.b[0] >= 0);
    REQUIRE(s.b[1] >= 0);
    REQUIRE(s.b[0] + s.b[1] <= 1 + 1e-12);
    const Vec3 q = s.on(basePositions, base.faces[s.face]);
    worst = std::max(worst, (inverse.at(q, &hint) - input.positions[i]).norm());
  }
  return worst;
}

}  // namespace

TEST_CASE("parametrization: removed vertices mapped back land on the input", "[remesh][parametrization]") {
  for (const TriMesh& input : {bumpyTorus(), test::shuffled(test::uvSphere(40, 80), 3)}) {
    const double diagonal = boundingBox(input.positions).diagonal();
    for (const size_t target : {size_t(60), size_t(400)}) {
      const BaseMesh base = remeshing::decimate(input, target);
      CAPTURE(input.positions.size(), target, base.faces.size());
      REQUIRE(base.param.size() == input.positions.size());
      CHECK(worstRoundTrip(input, base) <= 1e-6 * diagonal);
    }
  }
}

TEST_CASE("parametrization: base vertices sit at a corner of one of their faces", "[remesh][parametrization]") {
  const TriMesh input = bumpyTorus();
  const BaseMesh base = remeshing::decimate(input, 200);
  for (uint32_t b = 0; b < base.inputVertex.size(); ++b) {
    const remeshing::SurfacePoint& s = base.param[base.inputVertex[b]];
    const Triangle& t = base.faces[s.face];
    const double w[3] = {s.b[0], s.b[1], 1 - s.b[0] - s.b[1]};
    int corner = -1;
    for (int k = 0; k < 3; ++k)
      if (w[k] == 1.0) corner = k;
    REQUIRE(corner >= 0);
    CHECK(t[corner] == b);
  }
}

TEST_CASE("parametrization: a flattened one-ring turns once, and a fold is refused", "[remesh][parametrization]") {
  // A regular hexagon fan around vertex 0, lifted into a cone: the flattening opens it to
  // a full turn; collapsing the centre onto any ring vertex keeps the fan unfolded.
  TriMesh fan;
  fan.positions.push_back(Vec3(0, 0, 0.5));
  for (int i = 0; i < 6; ++i) fan.positions.push_back(Vec3(std::cos(i * M_PI / 3), std::sin(i * M_PI / 3), 0));
  std::vector<uint32_t> faces;
  for (uint32_t i = 0; i < 6; ++i) {
    fan.triangles.push_back({0, 1 + i, 1 + (i + 1) % 6});
    faces.push_back(i);
  }
  const remeshing::FlatRing r = remeshing::flattenRing(0, fan.positions, fan.triangles, faces);
  REQUIRE(r.valid);
  CHECK(r.closed);
  REQUIRE(r.flat.size() == 6);
  double turn = 0;
  for (size_t i = 0; i < 6; ++i) {
    const auto& a = r.flat[i];
    const auto& b = r.flat[(i + 1) % 6];
    turn += std::atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]);
  }
  CHECK(turn == Approx(2 * M_PI));
  for (uint32_t v = 1; v <= 6; ++v) CHECK(remeshing::flatFanValid(r, v));
  // Pull ring vertex 2 far out past its neighbours: the fan from vertex 5 folds.
  fan.positions[2] = Vec3(4 * std::cos(M_PI / 3), 4 * std::sin(M_PI / 3), 0);
  fan.positions[3] = Vec3(0.05 * std::cos(2 * M_PI / 3), 0.05 * std::sin(2 * M_PI / 3), 0);
  const remeshing::FlatRing bent = remeshing::flattenRing(0, fan.positions, fan.triangles, faces);
  REQUIRE(bent.valid);
  bool someFold = false;
  for (uint32_t v = 1; v <= 6; ++v) someFold |= !remeshing::flatFanValid(bent, v);
  CHECK(someFold);
}

namespace {

// The farthest input vertex from its place on the base (what the base misses of it).
double worstMiss(const TriMesh& input, const BaseMesh& base) {
  std::vector<Vec3> basePositions;
  for (const uint32_t v : base.inputVertex) basePositions.push_back(input.positions[v]);
  double worst = 0;
  for (uint32_t i = 0; i < input.positions.size(); ++i) {
    const remeshing::SurfacePoint& s = base.param[i];
    worst = std::max(worst, (s.on(basePositions, base.faces[s.face]) - input.positions[i]).norm());
  }
  return worst;
}

// A sphere with thin spikes, the extremities a coarse base must not lose.
TriMesh spikySphere() {
  TriMesh m = test::uvSphere(24, 48);
  for (uint32_t i = 37; i < m.positions.size(); i += 97) m.positions[i] *= 1.5;
  return test::shuffled(m, 5);
}

}  // namespace

TEST_CASE("bounded decimation: no input point farther from the base than quadric order leaves it",
          "[remesh][parametrization]") {
  const TriMesh input = spikySphere();
  const double diagonal = boundingBox(input.positions).diagonal();
  // 12 spikes: bases of 120 and 240 faces have room for their tips (at 40 neither order
  // keeps them all, and both miss about 15 % of the diagonal).
  for (const size_t target : {size_t(120), size_t(240)}) {
    const BaseMesh quadric = remeshing::decimate(input, target);
    const BaseMesh bounded = remeshing::decimate(input, target, {}, true, {}, 1e-3);
    CAPTURE(target, quadric.faces.size(), bounded.faces.size(), worstMiss(input, quadric) / diagonal,
            worstMiss(input, bounded) / diagonal);
    CHECK(bounded.faces.size() <= target + 2);
    CHECK(worstMiss(input, bounded) < 0.8 * worstMiss(input, quadric));
    CHECK(worstRoundTrip(input, bounded) <= 1e-6 * diagonal);  // still a parametrization
  }
  // Without the parametrization there is nothing to bound by: quadric order.
  const BaseMesh plain = remeshing::decimate(input, 40, {}, false, {}, 1e-3);
  CHECK(plain.faces == remeshing::decimate(input, 40, {}, false).faces);
}
