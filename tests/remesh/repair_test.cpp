// Cleaning's connectivity repairs end to end: a mesh the remesher used to refuse is
// repaired, remeshed, encoded and decoded, and the repair is reported.
#include <catch2/catch.hpp>

#include <string>

#include "clean_checks.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/metric.h"
#include "patchwave/remesh.h"
#include "patchwave/topology.h"
#include "support/test_meshes.h"

using namespace patchwave;
using test::hasNote;

namespace {

TriMesh joined(const TriMesh& a, const TriMesh& b, const Vec3& offset) {
  TriMesh out = a;
  const uint32_t n = uint32_t(a.positions.size());
  for (const Vec3& p : b.positions) out.positions.push_back(p + offset);
  for (Triangle t : b.triangles) out.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  return out;
}

// Remeshes, encodes and decodes `input`; returns the remesh report.
RemeshReport roundTrip(const TriMesh& input) {
  RemeshOptions options;
  options.levels = 2;
  RemeshReport report;
  auto sr = remesh(input, options, &report);
  REQUIRE(sr.ok());
  CHECK(report.outputTopology.manifold());
  CHECK(report.outputTopology.consistentlyOriented());
  CHECK(report.topologyPreserved);
  EncodeSource source;
  source.reference = &input;
  EncodeReport encoded;
  auto file = encodeBundle(*sr, {}, source, &encoded);
  REQUIRE(file.ok());
  auto decoded = decodeBundleFile(*file);
  REQUIRE(decoded.ok());
  CHECK(decoded->positions.size() == sr->positions.size());
  auto d = surfaceDistance(input, *decoded);
  REQUIRE(d.ok());
  CHECK(d->psnr > 0.9 * report.distance.psnr);
  return report;
}

}  // namespace

TEST_CASE("repair: two spheres touching at a vertex (a bowtie) encode and decode", "[remesh][codec]") {
  // The second sphere's south pole is the first's north pole, to the bit: welded into one
  // vertex of two fans, then split again.
  const TriMesh sphere = test::uvSphere(12, 24);
  const RemeshReport report = roundTrip(joined(sphere, sphere, Vec3(0, 0, 2)));
  CHECK(report.clean.weldedVertices == 1);
  CHECK(report.clean.splitVertices == 1);
  CHECK(report.clean.addedVertices == 1);
  CHECK(report.outputTopology.components == 2);
  CHECK(hasNote(report.clean, "split 1 vertex into one copy per fan"));
}

TEST_CASE("repair: a fin on a sphere's edge (three faces on it) encodes and decodes", "[remesh][codec]") {
  TriMesh mesh = test::uvSphere(12, 24);
  // A strip of 12 faces standing out from an edge of the equator.
  const uint32_t a = 1 + 5 * 24, b = a + 1;
  const Vec3 out = (mesh.positions[a] + mesh.positions[b]).normalized();
  uint32_t prevA = a, prevB = b;
  for (int k = 1; k <= 6; ++k) {
    const uint32_t na = uint32_t(mesh.positions.size()), nb = na + 1;
    mesh.positions.push_back(mesh.positions[a] + 0.08 * k * out);
    mesh.positions.push_back(mesh.positions[b] + 0.08 * k * out);
    mesh.triangles.push_back({prevA, prevB, nb});
    mesh.triangles.push_back({prevA, nb, na});
    prevA = na, prevB = nb;
  }
  REQUIRE(analyzeTopology(mesh).nonManifoldEdges == 1);
  const RemeshReport report = roundTrip(mesh);
  CHECK(report.clean.nonManifoldEdges == 1);
  CHECK(report.clean.separatedFaces == 1);
  CHECK(report.outputTopology.components == 2);  // the sphere, closed, and the fin apart
  CHECK(report.outputTopology.boundaryLoops == 1);
  CHECK(hasNote(report.clean, "cut 1 non-manifold edge into manifold sheets"));
}

TEST_CASE("repair: a point cloud or an empty mesh is refused by name", "[remesh]") {
  TriMesh cloud;
  cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  auto points = remesh(cloud);
  REQUIRE_FALSE(points.ok());
  CHECK_THAT(points.status().message(), Catch::Contains("point cloud") && Catch::Contains("does not code"));
  auto empty = remesh(TriMesh{});
  REQUIRE_FALSE(empty.ok());
  CHECK_THAT(empty.status().message(), Catch::Contains("empty mesh"));
}
