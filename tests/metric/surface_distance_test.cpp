#include <cmath>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "patchwave/metric.h"
#include "support/test_meshes.h"

using patchwave::MetricOptions;
using patchwave::StatusCode;
using patchwave::SurfaceDistance;
using patchwave::surfaceDistance;
using patchwave::TriMesh;
using patchwave::Vec3;

namespace {

TriMesh transformed(TriMesh mesh, double scale, const Vec3& offset) {
  for (Vec3& p : mesh.positions) p = scale * p + offset;
  return mesh;
}

// A unit sphere with smooth radial bumps of amplitude ~0.03.
TriMesh bumpySphere(int rings, int segments) {
  TriMesh mesh = patchwave::test::uvSphere(rings, segments);
  for (Vec3& p : mesh.positions) {
    p *= 1 + 0.03 * std::sin(5 * p.x()) * std::sin(4 * p.y() + 1) * std::cos(3 * p.z());
  }
  return mesh;
}

SurfaceDistance measure(const TriMesh& a, const TriMesh& b, MetricOptions options = {}) {
  auto result = surfaceDistance(a, b, options);
  REQUIRE(result.ok());
  return *result;
}

MetricOptions withSamples(size_t samples, unsigned threads = 0) {
  MetricOptions options;
  options.samples = samples;
  options.threads = threads;
  return options;
}

}  // namespace

TEST_CASE("surface distance: identical meshes are at distance zero") {
  for (const TriMesh& mesh :
       {patchwave::test::cube(), patchwave::test::torus(30, 16), patchwave::test::icosahedron()}) {
    const SurfaceDistance d = measure(mesh, patchwave::test::shuffled(mesh, 9));
    CHECK(d.rms < 1e-12);
    CHECK(d.hausdorff < 1e-12);
    CHECK(d.forward.mean < 1e-12);
    CHECK(d.backward.mean < 1e-12);
    CHECK(d.psnr > 200);
  }
  const TriMesh cube = patchwave::test::cube();
  const SurfaceDistance same = measure(cube, cube);
  CHECK(same.rms < 1e-12);
  CHECK(same.hausdorff < 1e-12);
}

TEST_CASE("surface distance: unit cube against a translated copy matches the integral") {
  // A = [0,1]^3, B = A + delta x. Per direction (the two mirror each other), with d the
  // distance to the other surface:
  //   face x=0: d = delta everywhere;
  //   face x=1 (inside B): d = min(delta, distance to the face's border), so
  //     integral d^2 = delta^2 (1-2 delta)^2 + int_0^delta t^2 4 (1-2t) dt;
  //   each side face: d = delta - x over the strip x < delta outside B, else 0.
  const double delta = 0.1;
  const double band = 4 * delta * delta * delta / 3 - 2 * std::pow(delta, 4);
  const double squared = delta * delta + delta * delta * std::pow(1 - 2 * delta, 2) + band + 4 * std::pow(delta, 3) / 3;
  // The same in the form the issue gives it: the two must agree.
  const double issueForm = delta * delta +
                           (delta * delta * std::pow(1 - 2 * delta, 2) + 4 * std::pow(delta, 3) * (1 - 2 * delta) / 3 +
                            2 * std::pow(delta, 4) / 3) +
                           4 * std::pow(delta, 3) / 3;
  REQUIRE(squared == Approx(issueForm).epsilon(1e-14));
  const double linear = delta + delta * std::pow(1 - 2 * delta, 2) + (2 * delta * delta - 8 * std::pow(delta, 3) / 3) +
                        4 * delta * delta / 2;
  const double rms = std::sqrt(squared / 6), mean = linear / 6;

  const TriMesh a = patchwave::test::cube();
  const TriMesh b = transformed(a, 1.0, Vec3(delta, 0, 0));
  const SurfaceDistance d = measure(a, b, withSamples(200000));
  CHECK(d.forward.samples == 200000);
  CHECK(d.backward.samples == 200000);
  CHECK(d.hausdorff == Approx(delta).epsilon(1e-12));
  CHECK(d.forward.hausdorff == Approx(delta).epsilon(1e-12));
  CHECK(d.backward.hausdorff == Approx(delta).epsilon(1e-12));
  // 1% would do for a metric; stratified placement gets within 0.01%, and 0.1% catches
  // placement that is merely coarse (16 points a triangle is 0.17% off).
  CHECK(d.forward.rms == Approx(rms).epsilon(1e-3));
  CHECK(d.backward.rms == Approx(rms).epsilon(1e-3));
  CHECK(d.forward.mean == Approx(mean).epsilon(1e-3));
  CHECK(d.backward.mean == Approx(mean).epsilon(1e-3));
  CHECK(d.rms == std::max(d.forward.rms, d.backward.rms));
}

TEST_CASE("surface distance: a sphere against the same sphere scaled by 1.01") {
  const TriMesh a = patchwave::test::uvSphere(120, 240);
  const TriMesh b = transformed(a, 1.01, Vec3::Zero());
  const SurfaceDistance d = measure(a, b, withSamples(300000));
  CHECK(d.forward.rms == Approx(0.01).epsilon(0.01));
  CHECK(d.backward.rms == Approx(0.01).epsilon(0.01));
  CHECK(d.forward.hausdorff == Approx(0.01).epsilon(0.01));
  CHECK(d.backward.hausdorff == Approx(0.01).epsilon(0.01));
  CHECK(d.forward.mean == Approx(0.01).epsilon(0.01));
}

TEST_CASE("surface distance: stable when the sample count doubles") {
  const TriMesh smooth = patchwave::test::uvSphere(40, 80);
  const TriMesh bumpy = bumpySphere(60, 120);
  const SurfaceDistance base = measure(smooth, bumpy);
  MetricOptions doubled;
  doubled.samples = 2 * base.forward.samples;
  const SurfaceDistance fine = measure(smooth, bumpy, doubled);
  REQUIRE(base.rms > 0.005);  // a pair worth measuring
  CHECK(fine.forward.samples == 2 * base.forward.samples);
  CHECK(fine.forward.rms == Approx(base.forward.rms).epsilon(0.02));
  CHECK(fine.backward.rms == Approx(base.backward.rms).epsilon(0.02));
  CHECK(fine.forward.mean == Approx(base.forward.mean).epsilon(0.02));
  CHECK(fine.hausdorff == Approx(base.hausdorff).epsilon(0.02));
}

TEST_CASE("surface distance: PSNR and diagonal come from the reference") {
  const TriMesh a = patchwave::test::torus(40, 20);
  const TriMesh b = bumpySphere(20, 40);
  const SurfaceDistance d = measure(a, b);
  CHECK(d.diagonal == patchwave::boundingBox(a.positions).diagonal());
  CHECK(d.psnr == Approx(20 * std::log10(d.diagonal / d.rms)).epsilon(1e-12));
  const SurfaceDistance swapped = measure(b, a);
  CHECK(swapped.diagonal == patchwave::boundingBox(b.positions).diagonal());
  CHECK(swapped.diagonal != d.diagonal);
  CHECK(swapped.psnr == Approx(20 * std::log10(swapped.diagonal / swapped.rms)).epsilon(1e-12));
  // With the default sample count both calls take the same samples, so the directions
  // merely swap.
  CHECK(swapped.forward.rms == d.backward.rms);
  CHECK(swapped.backward.hausdorff == d.forward.hausdorff);
  // Identical meshes differ by rounding only (+inf when every distance is exactly 0).
  CHECK(measure(a, a).psnr > 250);
}

TEST_CASE("surface distance: a small patch of a big plane is asymmetric") {
  // The patch [0,0.2]^2 lies inside the plane [0,1]^2: patch -> plane is 0; plane -> patch
  // has d^2 = max(x-0.2,0)^2 + max(y-0.2,0)^2, which integrates to 2 * 0.8^3 / 3.
  const TriMesh patch = transformed(patchwave::test::grid(4), 0.2, Vec3::Zero());
  const TriMesh plane = patchwave::test::grid(20);
  const SurfaceDistance d = measure(patch, plane, withSamples(100000));
  CHECK(d.forward.rms < 1e-12);
  CHECK(d.forward.hausdorff < 1e-12);
  CHECK(d.backward.hausdorff == Approx(0.8 * std::sqrt(2.0)).epsilon(1e-12));
  CHECK(d.backward.rms == Approx(std::sqrt(2 * std::pow(0.8, 3) / 3)).epsilon(0.01));
  CHECK(d.rms == d.backward.rms);
  CHECK(d.hausdorff == d.backward.hausdorff);
}

TEST_CASE("surface distance: a region restricts both directions to its box") {
  // B lifts the plane by 0.2 where x < 0.5 (a slanted strip joins the two halves): inside
  // x <= 0.4 B lies at 0.2 from A everywhere, inside x >= 0.6 it coincides with A.
  const TriMesh a = patchwave::test::grid(20);
  TriMesh b = a;
  for (Vec3& p : b.positions) p.z() = p.x() < 0.5 - 1e-9 ? 0.2 : 0.0;
  MetricOptions options = withSamples(40000);
  const SurfaceDistance whole = measure(a, b, options);
  CHECK(whole.hausdorff == Approx(0.2).epsilon(1e-9));

  options.hasRegion = true;
  options.region.min = Vec3(0.6, -1, -1);
  options.region.max = Vec3(2, 2, 1);
  const SurfaceDistance same = measure(a, b, options);
  CHECK(same.rms < 1e-12);
  CHECK(same.hausdorff < 1e-12);
  CHECK(same.forward.samples > 0);
  CHECK(same.forward.samples < whole.forward.samples / 2);

  options.region.min = Vec3(-1, -1, -1);
  options.region.max = Vec3(0.4, 2, 1);
  const SurfaceDistance lifted = measure(a, b, options);
  CHECK(lifted.backward.rms == Approx(0.2).epsilon(1e-9));
  CHECK(lifted.backward.hausdorff == Approx(0.2).epsilon(1e-9));
  CHECK(lifted.forward.hausdorff <= 0.2 + 1e-12);
  CHECK(lifted.rms == Approx(0.2).epsilon(1e-9));
  CHECK(lifted.psnr == Approx(20 * std::log10(whole.diagonal / 0.2)).epsilon(1e-9));

  // A box that misses a surface is refused rather than reported as zero error.
  options.region.min = Vec3(5, 5, 5);
  options.region.max = Vec3(6, 6, 6);
  auto missed = surfaceDistance(a, b, options);
  REQUIRE_FALSE(missed.ok());
  CHECK(missed.status().code() == StatusCode::kInvalidArgument);
  options.region = patchwave::Box3();
  CHECK_FALSE(surfaceDistance(a, b, options).ok());
}

TEST_CASE("surface distance: sample counts") {
  const TriMesh cube = patchwave::test::cube();
  const TriMesh sphere = patchwave::test::uvSphere(10, 20);  // 360 faces
  SECTION("default: ten times the larger face count, on both surfaces") {
    const SurfaceDistance d = measure(cube, sphere);
    CHECK(d.forward.samples == 3600);
    CHECK(d.backward.samples == 3600);
  }
  SECTION("at least one sample on every face") {
    const SurfaceDistance d = measure(cube, sphere, withSamples(100));
    CHECK(d.forward.samples == 100);
    CHECK(d.backward.samples == 360);
  }
  SECTION("faces below one sample's share get one and the total still matches") {
    // The pole triangles of this sphere hold about 0.3 samples' worth of area each.
    const TriMesh fine = patchwave::test::uvSphere(60, 120);
    const SurfaceDistance d = measure(fine, cube, withSamples(50000));
    CHECK(d.forward.samples == 50000);
  }
  SECTION("step: one sample per (step * diagonal)^2 of area") {
    MetricOptions options;
    options.step = 0.01;
    options.samples = 5;  // ignored
    const SurfaceDistance d = measure(cube, transformed(cube, 2.0, Vec3::Zero()), options);
    const double cell = 0.01 * std::sqrt(3.0);
    CHECK(double(d.forward.samples) == Approx(6 / (cell * cell)).margin(1));
    CHECK(double(d.backward.samples) == Approx(24 / (cell * cell)).margin(1));
  }
}

TEST_CASE("surface distance: zero-area faces and unreferenced vertices do not count") {
  const TriMesh a = patchwave::test::cube();
  const TriMesh b = transformed(a, 1.0, Vec3(0.1, 0.05, 0));
  TriMesh extra = a;
  extra.triangles.push_back({0, 0, 1});  // a zero-area face along an existing edge
  extra.triangles.push_back({1, 1, 1});
  extra.positions.push_back(Vec3(50, 50, 50));  // referenced by nothing
  const SurfaceDistance plain = measure(a, b, withSamples(20000));
  const SurfaceDistance padded = measure(extra, b, withSamples(20000));
  CHECK(padded.forward.samples == plain.forward.samples);
  CHECK(padded.forward.rms == Approx(plain.forward.rms).epsilon(1e-12));
  CHECK(padded.forward.mean == Approx(plain.forward.mean).epsilon(1e-12));
  CHECK(padded.forward.hausdorff == Approx(plain.forward.hausdorff).epsilon(1e-12));
  CHECK(padded.backward.rms == Approx(plain.backward.rms).epsilon(1e-12));
  CHECK(padded.backward.hausdorff == Approx(plain.backward.hausdorff).epsilon(1e-12));
}

TEST_CASE("surface distance: the thread count does not change a single bit") {
  const TriMesh a = patchwave::test::torus(60, 30);
  const TriMesh b = bumpySphere(30, 60);
  const SurfaceDistance one = measure(a, b, withSamples(60000, 1));
  for (unsigned threads : {2u, 3u, 8u, 0u}) {
    const SurfaceDistance many = measure(a, b, withSamples(60000, threads));
    CHECK(many.forward.rms == one.forward.rms);
    CHECK(many.forward.mean == one.forward.mean);
    CHECK(many.forward.hausdorff == one.forward.hausdorff);
    CHECK(many.backward.rms == one.backward.rms);
    CHECK(many.backward.mean == one.backward.mean);
    CHECK(many.backward.hausdorff == one.backward.hausdorff);
    CHECK(many.psnr == one.psnr);
  }
}

TEST_CASE("surface distance: progress rises on the caller's thread; the result is the same") {
  const TriMesh a = patchwave::test::torus(60, 30);
  const TriMesh b = bumpySphere(30, 60);
  const SurfaceDistance quiet = measure(a, b, withSamples(60000, 3));
  std::vector<double> fractions;
  const std::thread::id caller = std::this_thread::get_id();
  bool elsewhere = false;
  MetricOptions o = withSamples(60000, 3);
  o.progress = [&](double f) {
    fractions.push_back(f);
    elsewhere |= std::this_thread::get_id() != caller;
  };
  const SurfaceDistance heard = measure(a, b, o);
  CHECK_FALSE(elsewhere);
  REQUIRE(fractions.size() > 2);
  for (size_t i = 1; i < fractions.size(); ++i) CHECK(fractions[i] >= fractions[i - 1]);
  CHECK(fractions.back() <= 1.0);
  CHECK(heard.rms == quiet.rms);
  CHECK(heard.hausdorff == quiet.hausdorff);
}

TEST_CASE("surface distance: invalid input is refused") {
  const TriMesh cube = patchwave::test::cube();
  auto refused = [](const TriMesh& a, const TriMesh& b, MetricOptions options = {}) {
    auto result = surfaceDistance(a, b, options);
    REQUIRE_FALSE(result.ok());
    CHECK(result.status().code() == StatusCode::kInvalidArgument);
    return result.status().message();
  };
  CHECK_THAT(refused(TriMesh{}, cube), Catch::Contains("reference mesh has no faces"));
  CHECK_THAT(refused(cube, TriMesh{}), Catch::Contains("other mesh has no faces"));
  TriMesh pointsOnly = cube;
  pointsOnly.triangles.clear();
  refused(cube, pointsOnly);

  TriMesh badIndex = cube;
  badIndex.triangles[3][1] = 8;
  CHECK_THAT(refused(badIndex, cube), Catch::Contains("face 3 refers to vertex 8 of 8"));
  CHECK_THAT(refused(cube, badIndex), Catch::Contains("other mesh face 3"));

  TriMesh notFinite = cube;
  notFinite.positions[2].y() = std::nan("");
  CHECK_THAT(refused(notFinite, cube), Catch::Contains("vertex 2 is not finite"));

  TriMesh flat = cube;
  for (auto& t : flat.triangles) t[1] = t[0];
  CHECK_THAT(refused(cube, flat), Catch::Contains("zero area"));

  MetricOptions options;
  options.step = -1;
  refused(cube, cube, options);
  options.step = std::nan("");
  refused(cube, cube, options);
  options.step = 1e-9;
  CHECK_THAT(refused(cube, cube, options), Catch::Contains("samples"));
}

TEST_CASE("vertex distances: per-vertex error of a translated cube") {
  const double delta = 0.1;
  const TriMesh a = patchwave::test::cube();
  const TriMesh b = transformed(a, 1.0, Vec3(delta, 0, 0));
  auto distances = patchwave::vertexDistances(b, a, 2);
  REQUIRE(distances.ok());
  REQUIRE(distances->size() == b.vertexCount());
  for (size_t v = 0; v < b.vertexCount(); ++v) {
    // Vertices at x = delta lie on the side faces of A; those at x = 1 + delta are
    // delta past its face x = 1.
    const double expected = b.positions[v].x() > 1 ? delta : 0.0;
    CHECK((*distances)[v] == Approx(expected).margin(1e-12));
  }
  CHECK_FALSE(patchwave::vertexDistances(b, TriMesh{}).ok());
  TriMesh notFinite = b;
  notFinite.positions[0].x() = INFINITY;
  CHECK_FALSE(patchwave::vertexDistances(notFinite, a).ok());
  auto none = patchwave::vertexDistances(TriMesh{}, a);
  REQUIRE(none.ok());
  CHECK(none->empty());
}
