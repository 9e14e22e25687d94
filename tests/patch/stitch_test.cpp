#include "patch_test_util.h"
#include "support/mesh_checks.h"

using namespace patchwave;

using test::openEdges;

TEST_CASE("patches at mixed depths meet without cracks", "[patch]") {
  const test::Bumpy b = test::bumpy(3);
  const auto& [base, h, p, basePositions] = b;
  for (const auto& part : test::partitionsOf(base)) {
    INFO(part.name);
    const PatchLayout layout = test::layoutOf(h, part);
    const std::vector<Vec3> d = analyzePatches(h, layout, p, {WaveletFilter::kButterfly});
    for (int pattern = 0; pattern < 3; ++pattern) {
      std::vector<int> depth(layout.patchCount());
      for (uint32_t q = 0; q < depth.size(); ++q)
        depth[q] = pattern == 0 ? int(q % 4) : pattern == 1 ? 3 - int(q % 4) : 2;
      std::vector<Vec3> positions = synthesizePatches(h, layout, basePositions, d, {WaveletFilter::kButterfly});
      std::vector<uint32_t> facePatch;
      const std::vector<Triangle> faces = patchFaces(h, layout, depth, &positions, &facePatch);
      CHECK(openEdges(faces) == 0);
      CHECK(facePatch.size() == faces.size());
      for (const Triangle& t : faces)
        for (const uint32_t v : t) REQUIRE(v < positions.size());
      // Each patch covers at least its faces at its depth.
      std::vector<size_t> perPatch(layout.patchCount(), 0);
      for (const uint32_t q : facePatch) ++perPatch[q];
      for (uint32_t f = 0; f < h.faceCount(0); ++f) CHECK(perPatch[part.patchOfBaseFace[f]] >= 1);
    }
  }
}

TEST_CASE("equal depths need no stitching: the level's faces", "[patch]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = test::buildOf(base, 2);
  const PatchLayout layout = test::layoutOf(h, test::partitionsOf(base)[0]);
  std::vector<Vec3> positions = midpointPositions(h, base.positions);
  const size_t before = positions.size();
  const std::vector<Triangle> faces = patchFaces(h, layout, {1, 1}, &positions);
  CHECK(positions.size() == before);
  CHECK(faces.size() == h.faceCount(1));
}
