#include "patch_test_util.h"

using namespace patchwave;

// The base faces of which every face at their vertices lies in their patch.
size_t settledFaces(const TriMesh& base, const std::vector<uint32_t>& patchOfBaseFace) {
  std::vector<std::vector<uint32_t>> patchesAt(base.positions.size());
  for (uint32_t f = 0; f < base.triangles.size(); ++f)
    for (const uint32_t v : base.triangles[f]) patchesAt[v].push_back(patchOfBaseFace[f]);
  size_t settled = 0;
  for (uint32_t f = 0; f < base.triangles.size(); ++f) {
    bool alone = true;
    for (const uint32_t v : base.triangles[f])
      for (const uint32_t q : patchesAt[v]) alone &= q == patchOfBaseFace[f];
    settled += alone;
  }
  return settled;
}

TEST_CASE("patch analysis and synthesis invert each other", "[patch]") {
  // Also over 80 base faces (the icosahedron quadrisected once): there 36 of the 80 faces of the
  // half-sphere patches are settled, predicted at once by their patch's rule, beside the
  // faces near the borders, where synthesis computes the reference only in a band (NaN
  // elsewhere); on the icosahedron's halves 2 of 20 are.
  const TriMesh fine = test::bumpy(1, 1).base;
  CHECK(settledFaces(fine, test::partitionsOf(fine)[0].patchOfBaseFace) > 20);
  for (const int baseSplits : {0, 1}) {
    const test::Bumpy b = test::bumpy(3, baseSplits);
    const auto& [base, h, p, basePositions] = b;
    for (const auto& part : test::partitionsOf(base)) {
      INFO(part.name << ", base faces " << base.triangles.size());
      const PatchLayout layout = test::layoutOf(h, part);
      for (const WaveletFilter f : {WaveletFilter::kButterfly, WaveletFilter::kLinear}) {
        const std::vector<Vec3> d = analyzePatches(h, layout, p, {f});
        const std::vector<Vec3> back = synthesizePatches(h, layout, basePositions, d, {f});
        REQUIRE(back.size() == p.size());
        double worst = 0;
        for (size_t v = 0; v < p.size(); ++v) worst = std::max(worst, (back[v] - p[v]).norm());
        CHECK(worst < 1e-12);  // also false for NaN
        // Other details, as a decoder may get them: every vertex finite.
        const auto other = synthesizePatches(h, layout, basePositions, test::randomDetails(d.size(), 3), {f});
        CHECK(std::all_of(other.begin(), other.end(), [](const Vec3& x) { return x.allFinite(); }));
      }
    }
  }
}

TEST_CASE("one patch is the global transform, bit for bit", "[patch]") {
  const test::Bumpy b = test::bumpy(3);
  const auto& [base, h, p, basePositions] = b;
  const PatchLayout layout = test::layoutOf(h, test::partitionsOf(base)[3]);
  const std::vector<Vec3> global = analyze(h, p);
  const std::vector<Vec3> local = analyzePatches(h, layout, p, {WaveletFilter::kButterfly});
  REQUIRE(global.size() == local.size());
  CHECK(std::equal(global.begin(), global.end(), local.begin()));
}

TEST_CASE("a patch's vertices depend only on the base, its stream and its seams", "[patch]") {
  // Also over 80 base faces, where patches have settled faces (predicted by their own
  // rule at once, with no reference) beside those near their borders.
  for (const int baseSplits : {0, 1})
    for (const auto& part : test::partitionsOf(test::bumpy(3, baseSplits).base)) {
      const test::Bumpy b = test::bumpy(3, baseSplits);
      const auto& [base, h, p, basePositions] = b;
      INFO(part.name << ", base faces " << base.triangles.size());
      const PatchLayout layout = test::layoutOf(h, part);
      // Mixed filters: patch p uses Butterfly when p is even.
      std::vector<WaveletFilter> filters(layout.patchCount());
      for (uint32_t q = 0; q < filters.size(); ++q)
        filters[q] = q % 2 ? WaveletFilter::kLinear : WaveletFilter::kButterfly;
      const std::vector<Vec3> all = test::randomDetails(coefficientCount(h), 5);
      const std::vector<Vec3> full = synthesizePatches(h, layout, basePositions, all, filters);
      for (uint32_t a = 0; a < layout.patchCount(); ++a) {
        // Everything A does not need replaced by other values.
        const std::vector<uint32_t> needed = layout.streamsOfPatch(a);
        std::vector<Vec3> mine = test::randomDetails(all.size(), 100 + a);
        for (uint32_t k = 0; k < all.size(); ++k)
          if (std::find(needed.begin(), needed.end(), layout.owner(k)) != needed.end()) mine[k] = all[k];
        const std::vector<Vec3> alone = synthesizePatches(h, layout, basePositions, mine, filters);
        size_t differ = 0;
        for (const uint32_t v : test::patchVertices(h, layout, a)) differ += !(alone[v] == full[v]);
        CHECK(differ == 0);
      }
    }
}

TEST_CASE("a seam decodes identically from either side", "[patch]") {
  const test::Bumpy b = test::bumpy(3);
  const auto& [base, h, p, basePositions] = b;
  const PatchLayout layout = test::layoutOf(h, test::partitionsOf(base)[1]);
  REQUIRE(layout.seamCount() > 0);
  const std::vector<Vec3> all = analyzePatches(h, layout, p, {WaveletFilter::kButterfly});
  for (uint32_t s = 0; s < layout.seamCount(); ++s) {
    std::array<std::vector<Vec3>, 2> side;
    for (int i = 0; i < 2; ++i) {
      const std::vector<uint32_t> needed = layout.streamsOfPatch(layout.seam(s).patch[i]);
      std::vector<Vec3> d(all.size(), Vec3::Zero());
      for (uint32_t k = 0; k < all.size(); ++k)
        if (std::find(needed.begin(), needed.end(), layout.owner(k)) != needed.end()) d[k] = all[k];
      side[i] = synthesizePatches(h, layout, basePositions, d, {WaveletFilter::kButterfly});
    }
    size_t checked = 0, differ = 0;
    for (uint32_t k = 0; k < all.size(); ++k) {
      if (layout.owner(k) != layout.patchCount() + s) continue;
      const uint32_t v = h.vertexCount(0) + k;
      ++checked;
      differ += !(side[0][v] == side[1][v]) || (side[0][v] - p[v]).norm() > 1e-12;
    }
    CHECK(checked > 0);
    CHECK(differ == 0);
  }
}
