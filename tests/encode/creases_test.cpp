// Sharp creases end to end: the remesher keeps them as base edges, the bundle tags them,
// and the decoder predicts along them by the curve rule, so that a decoded surface keeps
// the input's dihedral angle across every tagged edge at every depth, with the streams
// whole or cut.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "encode_test_util.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/remesh.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

struct Encoded {
  SemiRegularMesh sr;
  std::vector<uint8_t> bundle;
  size_t creaseEdges = 0;
};

// The defaults a user gets (remesh sized by quality, creases at 40 degrees), with no exact
// tail: the streams alone must hold the creases.
Encoded encodeWithDefaults(const TriMesh& input, uint64_t targetBytes = 0) {
  RemeshReport report;
  auto sr = remesh(input, RemeshOptions{}, &report);
  REQUIRE(sr.ok());
  EncodeOptions options;
  options.exact = ExactTail::kNever;
  options.targetBytes = targetBytes;
  EncodeSource source;
  source.reference = &input;
  source.inputVertices = uint32_t(input.positions.size());
  source.inputFaces = uint32_t(input.triangles.size());
  auto bundle = encodeBundle(*sr, options, source);
  INFO(bundle.status().message());
  REQUIRE(bundle.ok());
  return {*sr, std::move(bundle).value(), report.baseCreaseEdges};
}

Vec3 faceNormal(const std::vector<Vec3>& p, const Triangle& t) {
  return (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalized();
}

// The dihedral angle (degrees between the two faces' normals) across every crease edge
// the decoder tagged, at `depth`, from the first `size` bytes of the file: the smallest
// and the largest.
struct AngleRange {
  double least = 180, most = 0;
  size_t edges = 0;
};

AngleRange creaseAngles(const std::vector<uint8_t>& file, int depth, size_t size) {
  auto opened = openBundleFile(file.data(), file.size());
  REQUIRE(opened.ok());
  BundleDecoder& decoder = opened->decoder;
  auto base = decodeBaseChunk(file.data() + decoder.index().chunks[0].offset, size_t(decoder.index().chunks[0].length));
  REQUIRE(base.ok());
  REQUIRE(decoder.setBaseMesh(*base).ok());
  REQUIRE(feedBundleFile(&decoder, file.data(), size).ok());
  auto mesh = decoder.mesh(depth);
  REQUIRE(mesh.ok());
  // The decoder's finest level holds faces only: the crease edges of every level come
  // from a complete hierarchy of the same base and creases.
  auto built = Hierarchy::build(uint32_t(base->positions.size()), base->triangles, decoder.hierarchy().levels());
  REQUIRE(built.ok());
  Hierarchy& h = *built;
  std::vector<uint8_t> crease(h.edgeCount(0), 0);
  for (const uint32_t e : decoder.index().creaseEdges) crease[e] = 1;
  REQUIRE(h.markCreases(crease).ok());
  REQUIRE(h.hasCreases());
  REQUIRE(mesh->triangles == h.faces(depth));
  REQUIRE(decoder.hierarchy().faces(depth) == h.faces(depth));
  AngleRange range;
  for (uint32_t e = 0; e < h.edgeCount(depth); ++e) {
    if (!h.isCrease(depth, e)) continue;
    const Edge& edge = h.edge(depth, e);
    const Vec3 n0 = faceNormal(mesh->positions, h.faces(depth)[edge.face[0]]);
    const Vec3 n1 = faceNormal(mesh->positions, h.faces(depth)[edge.face[1]]);
    const double degrees = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) * 180.0 / M_PI;
    range.least = std::min(range.least, degrees);
    range.most = std::max(range.most, degrees);
    ++range.edges;
  }
  return range;
}

// Every tagged edge at every depth parts its faces by 90 degrees, give or take `slack`;
// each level has twice the crease edges of the one before. From the first `size` bytes
// (all by default).
void checkRightAngles(const Encoded& e, double slack, size_t size = SIZE_MAX) {
  size_t expected = e.creaseEdges;
  for (int depth = 0; depth <= e.sr.levels; ++depth, expected *= 2) {
    INFO("depth " << depth);
    const AngleRange r = creaseAngles(e.bundle, depth, std::min(size, e.bundle.size()));
    CHECK(r.edges == expected);
    CHECK(r.least > 90 - slack);
    CHECK(r.most < 90 + slack);
  }
}

// Where the streams start: the header, index and base before.
uint64_t streamsStart(const std::vector<uint8_t>& file) {
  auto opened = openBundleFile(file.data(), file.size());
  REQUIRE(opened.ok());
  return opened->decoder.index().chunks[1].offset;
}

// A budget with the header, index and base and a third of the streams' bytes.
uint64_t thirdOfStreams(const std::vector<uint8_t>& file) {
  return streamsStart(file) + (file.size() - streamsStart(file)) / 3;
}

}  // namespace

TEST_CASE("creases: an irregular box stays a box at every depth, whole and cut", "[creases]") {
  const TriMesh box = test::irregularBox(8, 3);
  const Encoded whole = encodeWithDefaults(box);
  // The 12 edges of the cube, each at least one base edge.
  CHECK(whole.creaseEdges >= 12);
  CHECK(test::psnr(box, *decodeBundleFile(whole.bundle)) >= 90);
  checkRightAngles(whole, 1.0);
  // With a third of the streams' bytes the details are coarse, but the creases are predicted along
  // their chains: they stay straight and square.
  const Encoded cut = encodeWithDefaults(box, thirdOfStreams(whole.bundle));
  CHECK(cut.bundle.size() <= thirdOfStreams(whole.bundle));
  checkRightAngles(cut, 1.0);
  // The base alone, every level predicted: the curve rule along the edges (the four-point
  // rule keeps a straight chain straight) and wings reflected across them keep the sides
  // flat and square (Butterfly across them would round the box).
  checkRightAngles(whole, 1e-6, streamsStart(whole.bundle));
}

TEST_CASE("creases: a filleted block keeps its square edges and its curved creases", "[creases]") {
  const TriMesh block = test::filletedBlock();
  const Encoded whole = encodeWithDefaults(block);
  CHECK(whole.creaseEdges >= 12);
  CHECK(test::psnr(block, *decodeBundleFile(whole.bundle)) >= 90);
  checkRightAngles(whole, 10.0);
  const Encoded cut = encodeWithDefaults(block, thirdOfStreams(whole.bundle));
  checkRightAngles(cut, 10.0);
  checkRightAngles(whole, 10.0, streamsStart(whole.bundle));
}
