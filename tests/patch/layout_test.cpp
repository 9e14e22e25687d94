#include "patch_test_util.h"

using namespace patchwave;

TEST_CASE("every coefficient belongs to exactly one stream's tree", "[patch]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = test::buildOf(base, 3);
  for (const auto& part : test::partitionsOf(base)) {
    INFO(part.name);
    const PatchLayout layout = test::layoutOf(h, part);
    std::vector<int> covered(coefficientCount(h), 0);
    for (uint32_t s = 0; s < layout.streamCount(); ++s) {
      auto tree = layout.tree(h, s);
      REQUIRE(tree.ok());
      for (const uint32_t k : tree->coefficient) {
        ++covered[k];
        CHECK(layout.owner(k) == s);
      }
    }
    // Seam coefficients are coded once: in their seam's tree, in no patch's.
    CHECK(std::count(covered.begin(), covered.end(), 1) == long(covered.size()));
  }
}

TEST_CASE("seams: one per pair of neighbouring patches, on the base edges between them", "[patch]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = test::buildOf(base, 2);
  const auto parts = test::partitionsOf(base);
  const PatchLayout each = test::layoutOf(h, parts[2]);
  CHECK(each.seamCount() == 30);  // every edge of the icosahedron
  const PatchLayout one = test::layoutOf(h, parts[3]);
  CHECK(one.seamCount() == 0);
  const PatchLayout single = test::layoutOf(h, parts[4]);
  REQUIRE(single.seamCount() == 1);
  CHECK(single.seam(0).baseEdges.size() == 3);  // the one-face patch's three edges
  CHECK(single.streamsOfPatch(1) == std::vector<uint32_t>{1, 2});
  // A seam vertex of level 2 lies on a base edge between its two patches.
  for (uint32_t s = 0; s < each.seamCount(); ++s) {
    const auto& info = each.seam(s);
    REQUIRE(info.baseEdges.size() == 1);
    const Edge& e = h.edge(0, info.baseEdges[0]);
    CHECK(std::set<uint32_t>{e.face[0], e.face[1]} == std::set<uint32_t>{info.patch[0], info.patch[1]});
  }
  // Every seam edge of every level has its chain support; a single base edge's chain
  // has ends (no wrap-around).
  for (int j = 0; j < h.levels(); ++j) {
    CHECK(each.seamSegments(j).size() == size_t(30) << j);
    for (const SeamSegment& g : each.seamSegments(j)) CHECK((j > 0 || (g.o0 == kNone && g.o1 == kNone)));
  }
}

TEST_CASE("availability: base, own and own seams' vertices only", "[patch]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = test::buildOf(base, 2);
  const PatchLayout layout = test::layoutOf(h, test::partitionsOf(base)[0]);
  const uint32_t V0 = h.vertexCount(0);
  for (uint32_t v = 0; v < h.vertexCount(2); ++v) {
    if (v < V0) {
      CHECK((layout.available(v, 0) && layout.available(v, 1)));
      continue;
    }
    const uint32_t o = layout.owner(v - V0);
    if (layout.isSeamStream(o))
      CHECK((layout.available(v, 0) && layout.available(v, 1)));
    else
      CHECK(layout.available(v, 0) != layout.available(v, 1));
  }
}

TEST_CASE("a bad partition is refused", "[patch]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = test::buildOf(base, 1);
  CHECK_FALSE(PatchLayout::build(h, std::vector<uint32_t>(20, 0), 0).ok());
  CHECK_FALSE(PatchLayout::build(h, std::vector<uint32_t>(19, 0), 1).ok());
  std::vector<uint32_t> bad(20, 0);
  bad[7] = 3;
  auto r = PatchLayout::build(h, bad, 2);
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.status().message(), Catch::Contains("base face 7"));
}
