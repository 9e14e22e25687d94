#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "hierarchy/hierarchy.h"
#include "patchwave/metric.h"
#include "patchwave/remesh.h"
#include "remesh/remesh_internal.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

// A fine sphere (the input) and a coarse one with every vertex on it (a remesh as the
// resampler leaves it: its faces cut chords inside).
TriMesh onSphere(TriMesh m) {
  for (Vec3& p : m.positions) p.normalize();
  return m;
}

double rmsTo(const TriMesh& input, const TriMesh& remesh) {
  auto d = surfaceDistance(input, remesh);
  REQUIRE(d.ok());
  return d->rms;
}

// The smallest cosine between a face's normal before and after.
double leastTurn(const TriMesh& before, const TriMesh& after) {
  double least = 1;
  for (size_t f = 0; f < before.triangles.size(); ++f) {
    const Triangle& t = before.triangles[f];
    auto normal = [&](const TriMesh& m) {
      return (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]).normalized();
    };
    least = std::min(least, normal(before).dot(normal(after)));
  }
  return least;
}

}  // namespace

TEST_CASE("the fit moves vertices on a curved input off it, and its error drops", "[remesh][fit]") {
  const TriMesh input = onSphere(test::midpointSubdivide(test::icosahedron(), 5));
  const TriMesh coarse = onSphere(test::midpointSubdivide(test::icosahedron(), 2));
  TriMesh fitted = coarse;
  const std::vector<uint8_t> fixed(coarse.positions.size(), 0);
  const remeshing::FitReport report = remeshing::fitToInput(input, fixed, 1, &fitted);
  CHECK(report.samples > input.triangles.size() * 2);
  CHECK(report.moved == coarse.positions.size());
  const double before = rmsTo(input, coarse), after = rmsTo(input, fitted);
  INFO("RMS " << before << " -> " << after);
  // Chords under an arc: the error is one-sided, and a fit through the mean halves it
  // at least (on a sphere every vertex moves outwards).
  CHECK(after < 0.6 * before);
  for (size_t v = 0; v < coarse.positions.size(); ++v) CHECK(fitted.positions[v].norm() > 1.0);
  CHECK(leastTurn(coarse, fitted) >= 0.9);
}

TEST_CASE("the fit keeps fixed vertices, and does not depend on the thread count", "[remesh][fit]") {
  const TriMesh input = onSphere(test::midpointSubdivide(test::icosahedron(), 4));
  const TriMesh coarse = onSphere(test::midpointSubdivide(test::icosahedron(), 2));
  std::vector<uint8_t> fixed(coarse.positions.size(), 0);
  for (size_t v = 0; v < fixed.size(); v += 3) fixed[v] = 1;
  TriMesh one = coarse, two = coarse;
  remeshing::fitToInput(input, fixed, 1, &one);
  remeshing::fitToInput(input, fixed, 2, &two);
  size_t moved = 0;
  for (size_t v = 0; v < fixed.size(); ++v) {
    if (fixed[v]) CHECK(one.positions[v] == coarse.positions[v]);
    moved += one.positions[v] != coarse.positions[v];
    CHECK(one.positions[v] == two.positions[v]);
  }
  CHECK(moved > fixed.size() / 2);
}

TEST_CASE("the fit leaves a remesh of a flat input where it is, and ignores another sheet", "[remesh][fit]") {
  // A flat grid remeshed by itself: nothing to fit. Then a second sheet under it, facing
  // down (the other side of a thin part): its samples must not pull the grid.
  TriMesh grid = test::grid(12);
  TriMesh fitted = grid;
  const std::vector<uint8_t> fixed(grid.positions.size(), 0);
  remeshing::fitToInput(grid, fixed, 1, &fitted);
  for (size_t v = 0; v < grid.positions.size(); ++v) CHECK((fitted.positions[v] - grid.positions[v]).norm() < 1e-12);

  TriMesh twoSheets = grid;
  const uint32_t n = uint32_t(grid.positions.size());
  for (const Vec3& p : grid.positions) twoSheets.positions.push_back(p - Vec3(0, 0, 0.01));
  for (const Triangle& t : grid.triangles) twoSheets.triangles.push_back({t[0] + n, t[2] + n, t[1] + n});
  fitted = grid;
  remeshing::fitToInput(twoSheets, fixed, 1, &fitted);
  for (size_t v = 0; v < grid.positions.size(); ++v) CHECK((fitted.positions[v] - grid.positions[v]).norm() < 1e-12);
}

TEST_CASE("remeshing fits by default and reports it; --no-fit keeps vertices on the input", "[remesh][fit]") {
  // A bumpy sphere (noise along the normal) remeshed at its default size, with and
  // without the fit.
  TriMesh input = test::uvSphere(40, 80);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> bump(-0.002, 0.002);
  for (Vec3& p : input.positions) p *= 1 + bump(rng);
  RemeshOptions options;
  options.threads = 1;
  RemeshReport fitted, plain;
  auto a = remesh(input, options, &fitted);
  options.fit = false;
  auto b = remesh(input, options, &plain);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(fitted.fitMoved > a->positions.size() / 2);
  CHECK(plain.fitMoved == 0);
  INFO("PSNR " << plain.distance.psnr << " -> " << fitted.distance.psnr);
  CHECK(fitted.distance.psnr > plain.distance.psnr + 0.5);
  CHECK(fitted.flippedVsInput <= plain.flippedVsInput + 2);
}

TEST_CASE("fitLevels keeps the corners of sharp folds, where frames are unstable", "[remesh][fit]") {
  // A grid folded along x = 0.5 into a narrow V (the halves 20 degrees apart, so the
  // fold's faces turn by 160 degrees), quadrisected once; the input is the same V pushed
  // out along z, so every free vertex has somewhere to go.
  const int n = 8;
  const TriMesh grid = test::grid(n);
  SemiRegularMesh sr;
  sr.baseVertexCount = uint32_t(grid.positions.size());
  sr.baseFaces = grid.triangles;
  sr.levels = 1;
  auto h = Hierarchy::build(sr.baseVertexCount, sr.baseFaces, 1);
  REQUIRE(h.ok());
  const double opening = 20.0 * 3.14159265358979 / 180;
  auto fold = [&](Vec3 p) {
    if (p.x() <= 0.5) return p;
    const double s = p.x() - 0.5;
    return Vec3(0.5 - s * std::cos(opening), p.y(), s * std::sin(opening));
  };
  sr.positions = midpointPositions(*h, grid.positions);
  for (Vec3& p : sr.positions) p = fold(p);
  TriMesh input = test::midpointSubdivide(grid, 3);
  for (Vec3& p : input.positions) p = fold(p) + Vec3(0, 0, 0.004 * std::sin(9 * p.y()));
  const std::vector<Vec3> before = sr.positions;
  const remeshing::FitReport report = remeshing::fitLevels(input, *h, 1, &sr.positions);
  size_t onFold = 0, movedOff = 0;
  for (uint32_t v = 0; v < before.size(); ++v) {
    // The fold line's vertices are the ends of its edges, whose faces turn by 160 degrees.
    const bool foldLine = std::abs(before[v].x() - 0.5) < 1e-12 && before[v].z() == 0;
    if (foldLine) {
      ++onFold;
      CHECK(sr.positions[v] == before[v]);
    }
    movedOff += sr.positions[v] != before[v];
  }
  CHECK(onFold > 10);
  CHECK(movedOff > 20);
  // Every fold-line vertex, and the corners beside it, are held for their frames; a flat
  // grid holds none.
  CHECK(report.unstable >= onFold);
  std::vector<Vec3> flat = midpointPositions(*h, grid.positions);
  CHECK(remeshing::fitLevels(test::midpointSubdivide(grid, 3), *h, 1, &flat).unstable == 0);
}
