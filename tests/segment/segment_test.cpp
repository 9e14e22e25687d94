#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <random>

#include "patchwave/io.h"
#include "patchwave/semi_regular.h"
#include "segment/segment_stages.h"
#include "segment_test_util.h"
#include "wavelet/transform.h"

using namespace patchwave;
using namespace patchwave::segment_test;

namespace {

// A sphere of 320 base faces, 3 levels; the cap z > 0.5 (a quarter of the area) is
// rough at levels 2 and 3 (radial noise of 3% of the radius), the rest is smooth.
struct CapSphere {
  TriMesh base = icosphere(2);
  Hierarchy h = buildOf(base, 3);
  std::vector<Vec3> positions = roughCapSphere(h, base, 0.5, 2, 0.03, 11);
};

const CapSphere& capSphere() {
  static const CapSphere s;
  return s;
}

// Share of base faces well inside the cap (centroid z > 0.65) that are rough, and of
// faces well outside (z < 0.35) that are smooth.
std::pair<double, double> capAgreement(const TriMesh& base, const Partition& p) {
  size_t in = 0, inRough = 0, out = 0, outSmooth = 0;
  for (uint32_t f = 0; f < base.triangles.size(); ++f) {
    const double z = centroid(base, f).normalized().z();
    if (z > 0.65) {
      ++in;
      inRough += p.clusterOfBaseFace(f) == 1;
    } else if (z < 0.35) {
      ++out;
      outSmooth += p.clusterOfBaseFace(f) == 0;
    }
  }
  return {double(inRough) / double(in), double(outSmooth) / double(out)};
}

SegmentOptions withRule(AggregationRule rule) {
  SegmentOptions o;
  o.rule = rule;
  return o;
}

}  // namespace

TEST_CASE("a noisy cap on a smooth sphere becomes the rough patch, by both rules", "[segment]") {
  const CapSphere& s = capSphere();
  for (AggregationRule rule : {AggregationRule::kFirstLevel, AggregationRule::kCoarsest}) {
    auto p = segmentSurface(s.h, s.positions, WaveletFilter::kButterfly, withRule(rule));
    REQUIRE(p.ok());
    INFO("rule " << int(rule) << ": " << p->stats.regions << " regions, " << 100 * p->stats.roughShare << "% rough");
    checkPatches(s.h, *p);
    const auto [inside, outside] = capAgreement(s.base, *p);
    CHECK(inside >= 0.95);
    CHECK(outside >= 0.95);
    CHECK(p->stats.regions >= 2);
    CHECK(p->stats.regions <= 4);
    // The cap is a quarter of the sphere.
    CHECK(p->stats.roughShare > 0.15);
    CHECK(p->stats.roughShare < 0.40);
    CHECK(p->supportLevel == supportLevel(rule, 3));
    CHECK(p->vertexCluster.size() == s.h.vertexCount(p->supportLevel));
    CHECK(p->faceCluster[p->supportLevel].size() == s.h.faceCount(p->supportLevel));
  }
}

TEST_CASE("rule 2 gives no more regions than rule 1", "[segment]") {
  // The paper's observation (Table 1): the coarse classification already smooths the
  // partition. Checked on the cap sphere and on a sphere with two noisy caps.
  const CapSphere& s = capSphere();
  std::vector<Vec3> twoCaps = s.positions;  // a second cap, around the south pole
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (uint32_t v = 0; v < twoCaps.size(); ++v)
    if (s.h.vertexLevel(v) >= 2 && twoCaps[v].z() < -0.7) twoCaps[v] *= 1.0 + 0.03 * u(rng);
  const std::vector<const std::vector<Vec3>*> cases = {&s.positions, &twoCaps};
  for (const std::vector<Vec3>* positions : cases) {
    auto one = segmentSurface(s.h, *positions, WaveletFilter::kButterfly, withRule(AggregationRule::kFirstLevel));
    auto two = segmentSurface(s.h, *positions, WaveletFilter::kButterfly, withRule(AggregationRule::kCoarsest));
    REQUIRE(one.ok());
    REQUIRE(two.ok());
    INFO("rule 1: " << one->stats.regions << ", rule 2: " << two->stats.regions);
    CHECK(two->stats.regions <= one->stats.regions);
  }
}

TEST_CASE("rule 1 projects its support classification down by the 3-of-4 rule", "[segment]") {
  const CapSphere& s = capSphere();
  auto p = segmentSurface(s.h, s.positions, WaveletFilter::kButterfly, withRule(AggregationRule::kFirstLevel));
  REQUIRE(p.ok());
  REQUIRE(p->supportLevel == 2);
  for (int j = 2; j > 0; --j) CHECK(p->faceCluster[j - 1] == projectToCoarser(p->faceCluster[j]));
  CHECK(p->faceCluster[3].empty());
  CHECK(p->stats.supportLevel == 2);
  CHECK(p->stats.supportRoughShare > 0.15);
  CHECK(p->stats.supportRoughShare < 0.40);
  CHECK(p->stats.vertices == s.h.vertexCount(3));
  CHECK(p->stats.faces == s.h.faceCount(3));
}

TEST_CASE("segmentation is deterministic", "[segment]") {
  const CapSphere& s = capSphere();
  auto a = segmentSurface(s.h, s.positions);
  auto b = segmentSurface(s.h, s.positions);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a->patchOfBaseFace == b->patchOfBaseFace);
  CHECK(a->clusterOfPatch == b->clusterOfPatch);
  CHECK(a->supportValue == b->supportValue);
}

TEST_CASE("the polar angle separates details that differ only in direction", "[segment]") {
  // Hand-made details of equal magnitude: tangential in the cap, normal elsewhere.
  const CapSphere& s = capSphere();
  const std::vector<Vec3> sphere = roughCapSphere(s.h, s.base, 2.0, 0, 0.0, 1);  // no cap: smooth
  std::vector<Vec3> details(detailOffset(s.h, 3));
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> size(0.9, 1.1);
  for (int j = 0; j < 3; ++j)
    for (uint32_t e = 0; e < s.h.edgeCount(j); ++e) {
      const double m = size(rng);
      const bool cap = sphere[s.h.oddVertex(j, e)].z() > 0.5;
      details[detailOffset(s.h, j) + e] = cap ? Vec3(0, m * 0.6, m * 0.8) : Vec3(m, 0, 0);
    }
  SegmentOptions o;
  o.polarAngle = true;
  auto p = segment(s.h, details, o);
  REQUIRE(p.ok());
  CHECK(p->supportAngle.size() == p->supportValue.size());
  CHECK(p->clusterCentre.size() == 4);
  const auto [inside, outside] = capAgreement(s.base, *p);
  CHECK(inside >= 0.95);
  CHECK(outside >= 0.95);
  // Magnitude alone cannot see the cap: its clusters do not follow it.
  auto blind = segment(s.h, details);
  REQUIRE(blind.ok());
  CHECK(blind->supportAngle.empty());
  const auto [blindIn, blindOut] = capAgreement(s.base, *blind);
  CHECK(blindIn + blindOut < 1.6);
}

TEST_CASE("more clusters: ordered by mean, rough share counts every cluster above 0", "[segment]") {
  const CapSphere& s = capSphere();
  SegmentOptions o;
  o.clusters = 3;
  auto p = segmentSurface(s.h, s.positions, WaveletFilter::kButterfly, o);
  REQUIRE(p.ok());
  REQUIRE(p->clusterCentre.size() == 3);
  CHECK(p->clusterCentre[0] <= p->clusterCentre[1]);
  CHECK(p->clusterCentre[1] <= p->clusterCentre[2]);
  for (uint8_t c : p->clusterOfPatch) CHECK(c < 3);
  checkPatches(s.h, *p);
  size_t rough = 0;
  for (uint32_t f = 0; f < s.h.faceCount(0); ++f) rough += p->clusterOfBaseFace(f) > 0;
  CHECK(p->stats.roughShare == Approx(double(rough) / s.h.faceCount(0)));
  // One cluster: one patch for the whole (connected) sphere, unless it is cut.
  o.clusters = 1;
  o.sizes.maxFaces = 0;
  auto single = segmentSurface(s.h, s.positions, WaveletFilter::kButterfly, o);
  REQUIRE(single.ok());
  CHECK(single->patchCount() == 1);
  CHECK(single->stats.roughShare == 0.0);
}

TEST_CASE("segmentation refuses what it cannot segment", "[segment]") {
  const CapSphere& s = capSphere();
  const Hierarchy flat = buildOf(s.base, 0);
  auto none = segment(flat, {});
  REQUIRE_FALSE(none.ok());
  CHECK(none.status().code() == StatusCode::kInvalidArgument);
  CHECK_THAT(none.status().message(), Catch::Contains("level"));
  CHECK_FALSE(segment(s.h, std::vector<Vec3>(10)).ok());
  CHECK_FALSE(segmentSurface(s.h, std::vector<Vec3>(10)).ok());
  SegmentOptions o;
  o.clusters = 0;
  CHECK_FALSE(segmentSurface(s.h, s.positions, WaveletFilter::kButterfly, o).ok());
  o.clusters = 17;
  CHECK_FALSE(segmentSurface(s.h, s.positions, WaveletFilter::kButterfly, o).ok());
  o = {};
  o.trimSigmas = 0;
  CHECK_FALSE(segmentSurface(s.h, s.positions, WaveletFilter::kButterfly, o).ok());
}

TEST_CASE("patch colours: one per patch, the smooth cluster darker", "[segment]") {
  const CapSphere& s = capSphere();
  auto p = segmentSurface(s.h, s.positions);
  REQUIRE(p.ok());
  const std::vector<Rgb> colors = patchFaceColors(*p, s.h.levels());
  REQUIRE(colors.size() == s.h.faceCount(3));
  std::vector<Rgb> ofPatch(p->patchCount());
  std::vector<bool> seen(p->patchCount(), false);
  for (uint32_t f = 0; f < colors.size(); ++f) {
    const uint32_t id = p->patchOfBaseFace[Hierarchy::baseAncestor(3, f)];
    if (!seen[id]) ofPatch[id] = colors[f];
    seen[id] = true;
    CHECK(colors[f] == ofPatch[id]);
  }
  int darkestRough = 255, brightestSmooth = 0;
  for (uint32_t id = 0; id < p->patchCount(); ++id) {
    const int brightness = *std::max_element(ofPatch[id].begin(), ofPatch[id].end());
    if (p->clusterOfPatch[id] == 0)
      brightestSmooth = std::max(brightestSmooth, brightness);
    else
      darkestRough = std::min(darkestRough, brightness);
  }
  CHECK(brightestSmooth < darkestRough);
  for (size_t a = 0; a < ofPatch.size(); ++a)
    for (size_t b = a + 1; b < ofPatch.size(); ++b) CHECK(ofPatch[a] != ofPatch[b]);
}

TEST_CASE("Table 1 figures of the shared SGIM bunny", "[segment][shared]") {
  const std::filesystem::path path = std::filesystem::path(PATCHWAVE_SHARED_DATA) / "bunny_sgim_sr7.ply";
  if (!std::filesystem::exists(path)) {
    WARN("no " << path.string());
    return;
  }
  auto mesh = readMesh(path.string());
  REQUIRE(mesh.ok());
  auto sr = detectSubdivision(*mesh);
  REQUIRE(sr.ok());
  REQUIRE(sr->levels == 7);
  const Hierarchy h = buildOf(TriMesh{std::vector<Vec3>(sr->baseVertexCount), sr->baseFaces}, sr->levels);
  size_t regions[2] = {0, 0};
  for (AggregationRule rule : {AggregationRule::kFirstLevel, AggregationRule::kCoarsest}) {
    auto p = segmentSurface(h, sr->positions, WaveletFilter::kButterfly, withRule(rule));
    REQUIRE(p.ok());
    checkPatches(h, *p);
    regions[int(rule) - 1] = p->stats.regions;
    WARN("bunny_sgim_sr7 rule " << int(rule) << ": " << p->stats.vertices << " vertices, " << p->stats.faces
                                << " faces, " << p->stats.regions << " regions, " << 100 * p->stats.roughShare
                                << "% rough (support level " << p->stats.supportLevel << ": " << p->stats.supportRegions
                                << " regions, " << 100 * p->stats.supportRoughShare << "% rough)");
  }
  CHECK(regions[0] >= 1);
  CHECK(regions[1] >= 1);
}
