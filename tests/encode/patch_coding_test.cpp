// Patch coding end to end: partitions (ordinary and degenerate), independence of a patch
// decoded alone, damaged streams, budgets in the rate-distortion order, regions of
// interest and crack-free mixed depths.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "encode/stages.h"
#include "encode_test_util.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/metric.h"
#include "support/mesh_checks.h"
#include "support/test_meshes.h"
#include "wavelet/transform.h"

using namespace patchwave;

namespace {

using test::bumpySphere;
using test::detected;
using test::differingPositions;
using test::openEdges;
using test::psnr;

// Partitions of the detected mesh's base faces (its order).
std::map<std::string, std::vector<uint32_t>> partitionsOf(const SemiRegularMesh& sr) {
  const uint32_t F = uint32_t(sr.baseFaces.size());
  std::map<std::string, std::vector<uint32_t>> out;
  std::vector<uint32_t> halves(F), bands(F), each(F), single(F, 0);
  for (uint32_t f = 0; f < F; ++f) {
    const Triangle& t = sr.baseFaces[f];
    const double z = (sr.positions[t[0]] + sr.positions[t[1]] + sr.positions[t[2]]).z() / 3;
    halves[f] = z > 0;
    bands[f] = z < -0.3 ? 0 : z < 0.3 ? 1 : 2;
    each[f] = f;
  }
  single[5] = 1;
  out["halves"] = halves;
  out["bands"] = bands;
  out["every face a patch"] = each;
  out["one patch"] = std::vector<uint32_t>(F, 0);
  out["one-face patch"] = single;
  return out;
}

// The icosahedron subdivided three times, by midpoints (which the linear filter predicts
// exactly) where a vertex lies above z = zc, by Butterfly (which predicts that exactly)
// elsewhere, detected from a shuffled copy; `input` gets the mesh before shuffling.
SemiRegularMesh facetedAbove(double zc, TriMesh* input) {
  const TriMesh ico = test::icosahedron();
  auto hierarchy = Hierarchy::build(uint32_t(ico.positions.size()), ico.triangles, 3);
  REQUIRE(hierarchy.ok());
  WaveletOptions linear;
  linear.filter = WaveletFilter::kLinear;
  const std::vector<Vec3> faceted = synthesize(*hierarchy, ico.positions, {}, linear);
  const std::vector<Vec3> smooth = synthesize(*hierarchy, ico.positions, {});
  input->triangles = hierarchy->faces(3);
  input->positions.clear();
  for (size_t v = 0; v < smooth.size(); ++v) input->positions.push_back(faceted[v].z() > zc ? faceted[v] : smooth[v]);
  return detected(test::shuffled(*input, 5));
}

// Quarters: by the side of z = 0 and of x = 0 of each base face's centroid.
std::vector<uint32_t> quarters(const SemiRegularMesh& sr) {
  std::vector<uint32_t> partition;
  for (const Triangle& t : sr.baseFaces) {
    const Vec3 c = (sr.positions[t[0]] + sr.positions[t[1]] + sr.positions[t[2]]) / 3;
    partition.push_back((c.z() > 0 ? 2 : 0) + (c.x() > 0 ? 1 : 0));
  }
  return partition;
}

BundleDecoder openWithBase(const std::vector<uint8_t>& file) {
  auto decoder = BundleDecoder::open(file.data(), file.size());
  REQUIRE(decoder.ok());
  const ChunkRecord base = decoder->index().chunks[0];
  auto baseMesh = decodeBaseChunk(file.data() + base.offset, size_t(base.length));
  REQUIRE(baseMesh.ok());
  REQUIRE(decoder->setBaseMesh(*baseMesh).ok());
  return std::move(decoder).value();
}

void feedWhole(BundleDecoder& d, const std::vector<uint8_t>& file, uint32_t s) {
  const ChunkRecord& c = d.index().chunks[d.index().stream(s).chunk];
  REQUIRE(d.feedStream(s, file.data() + c.offset, size_t(c.length)).ok());
  REQUIRE(d.finishStream(s).ok());
}

// Vertices of the finest faces of patch p.
std::vector<uint32_t> verticesOf(const BundleDecoder& d, uint32_t p) {
  const Hierarchy& h = d.hierarchy();
  const int L = h.levels();
  std::vector<uint32_t> out;
  for (uint32_t f = 0; f < h.faceCount(L); ++f)
    if (d.index().patchOfBaseFace[Hierarchy::baseAncestor(L, f)] == p)
      for (const uint32_t v : h.faces(L)[f]) out.push_back(v);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Encodes `sr` with the named partition.
std::vector<uint8_t> encodedWith(const SemiRegularMesh& sr, const std::vector<uint32_t>& partition,
                                 EncodeReport* report = nullptr) {
  EncodeOptions options;
  options.partition = &partition;
  auto file = encodeBundle(sr, options, {}, report);
  REQUIRE(file.ok());
  return std::move(file).value();
}

}  // namespace

TEST_CASE("partitions, degenerate ones too, encode and decode; a patch alone is bit-identical", "[bundle][patch]") {
  const TriMesh input = bumpySphere(3);
  const SemiRegularMesh sr = detected(input);
  EncodeOptions global;
  auto globalFile = encodeBundle(sr, global);
  REQUIRE(globalFile.ok());
  auto globalMesh = decodeBundleFile(*globalFile);
  REQUIRE(globalMesh.ok());
  const double globalPsnr = psnr(input, *globalMesh);
  CHECK(globalPsnr > 70);
  for (const auto& [name, partition] : partitionsOf(sr)) {
    INFO(name);
    EncodeReport report;
    const std::vector<uint8_t> bytes = encodedWith(sr, partition, &report);
    const std::vector<uint8_t>* file = &bytes;
    auto index = readBundleIndex(file->data(), file->size());
    REQUIRE(index.ok());
    const uint32_t patches = *std::max_element(partition.begin(), partition.end()) + 1;
    CHECK(index->patches.size() == patches);
    CHECK(index->seams.size() == report.seams);
    auto whole = decodeBundleFile(*file);
    REQUIRE(whole.ok());
    CHECK(psnr(input, *whole) > globalPsnr - 3);

    BundleDecoder all = openWithBase(*file);
    for (uint32_t s = 0; s < all.streamCount(); ++s) feedWhole(all, *file, s);
    auto full = all.mesh();
    REQUIRE(full.ok());
    CHECK(full->positions == whole->positions);
    for (uint32_t p = 0; p < patches; ++p) {
      BundleDecoder alone = openWithBase(*file);
      for (const uint32_t s : alone.streamsOfPatch(p)) feedWhole(alone, *file, s);
      auto mine = alone.mesh();
      REQUIRE(mine.ok());
      CHECK(differingPositions(mine->positions, full->positions, verticesOf(alone, p)) == 0);
    }
  }
}

TEST_CASE("a damaged seam or patch stream leaves the others whole", "[bundle][patch][faults]") {
  const TriMesh input = bumpySphere(3);
  const SemiRegularMesh sr = detected(input);
  const std::vector<uint32_t> partition = partitionsOf(sr)["bands"];
  const std::vector<uint8_t> bytes = encodedWith(sr, partition);
  const std::vector<uint8_t>* file = &bytes;
  auto good = decodeBundleFile(*file);
  REQUIRE(good.ok());
  BundleDecoder probe = openWithBase(*file);
  const BundleIndex& index = probe.index();
  REQUIRE(index.seams.size() >= 2);
  for (const uint32_t damaged : {uint32_t(index.patches.size()), 1u}) {
    std::vector<uint8_t> bad = *file;
    const ChunkRecord& c = index.chunks[index.stream(damaged).chunk];
    bad[c.offset + c.length / 2] ^= 0x5a;
    DecodeReport report;
    auto mesh = decodeBundleFile(bad, UINT64_MAX, -1, &report);
    REQUIRE(mesh.ok());
    REQUIRE(report.damagedStreams == std::vector<uint32_t>{damaged});
    // Patches that do not need the damaged stream are bit-identical.
    for (uint32_t p = 0; p < index.patches.size(); ++p) {
      const auto needed = probe.streamsOfPatch(p);
      if (std::find(needed.begin(), needed.end(), damaged) != needed.end()) continue;
      CHECK(differingPositions(mesh->positions, good->positions, verticesOf(probe, p)) == 0);
    }
  }
}

TEST_CASE("budgets are spent in the rate-distortion order; more bytes, less error", "[bundle][patch]") {
  const TriMesh input = bumpySphere(4);
  const SemiRegularMesh sr = detected(input);
  const std::vector<uint32_t> partition = partitionsOf(sr)["bands"];
  EncodeOptions options;
  options.partition = &partition;
  auto file = encodeBundle(sr, options);
  REQUIRE(file.ok());
  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  const uint64_t fixed = fixedBundleBytes(*index);
  SelectiveDecode tooFew;
  tooFew.bytes = fixed - 1;
  CHECK_FALSE(decodeBundleSelective(*file, tooFew).ok());
  std::vector<double> quality;
  for (double f : {0.0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0}) {
    SelectiveDecode r;
    r.bytes = fixed + uint64_t(f * double(file->size() - fixed));
    DecodeReport report;
    auto mesh = decodeBundleSelective(*file, r, &report);
    REQUIRE(mesh.ok());
    CHECK(report.bytesUsed <= r.bytes);
    quality.push_back(psnr(input, mesh->mesh));
  }
  for (size_t i = 1; i < quality.size(); ++i) CHECK(quality[i] >= quality[i - 1] - 0.5);
  CHECK(quality.back() > quality.front() + 20);
  // A rate target cuts the streams along the same order.
  EncodeOptions cut = options;
  cut.targetBytes = fixed + (file->size() - fixed) / 3;
  auto small = encodeBundle(sr, cut);
  REQUIRE(small.ok());
  CHECK(small->size() <= cut.targetBytes);
  auto smallMesh = decodeBundleFile(*small);
  REQUIRE(smallMesh.ok());
  CHECK(psnr(input, *smallMesh) > quality.front() + 5);
}

TEST_CASE("region of interest: the ROI whole, the others base, subdivided or cut; no cracks", "[bundle][patch]") {
  const TriMesh input = bumpySphere(3);
  const SemiRegularMesh sr = detected(input);
  const std::vector<uint32_t> partition = partitionsOf(sr)["bands"];
  const std::vector<uint8_t> bytes = encodedWith(sr, partition);
  const std::vector<uint8_t>* file = &bytes;
  auto whole = decodeBundleFile(*file);
  REQUIRE(whole.ok());
  BundleDecoder probe = openWithBase(*file);
  for (const OthersMode mode : {OthersMode::kBase, OthersMode::kSubdivision, OthersMode::kBytes}) {
    SelectiveDecode r;
    r.roi = {1};
    r.others = mode;
    r.othersBytes = 100;
    DecodeReport report;
    auto mesh = decodeBundleSelective(*file, r, &report);
    REQUIRE(mesh.ok());
    CHECK(openEdges(mesh->mesh.triangles) == 0);
    CHECK(differingPositions(mesh->mesh.positions, whole->positions, verticesOf(probe, 1)) == 0);
    if (mode == OthersMode::kBase) {
      // Patch 0 and 2 are their base faces.
      size_t coarse = 0;
      for (const uint32_t p : mesh->facePatch) coarse += p != 1;
      size_t base = 0;
      for (const uint32_t p : partition) base += p != 1;
      CHECK(coarse >= base);
      CHECK(coarse < base * 64 / 2);  // far fewer than at the finest level
    }
  }
  SelectiveDecode bad;
  bad.roi = {7};
  CHECK_FALSE(decodeBundleSelective(*file, bad).ok());
}

TEST_CASE("mixed depths through the decoder: closed and crack-free", "[bundle][patch]") {
  const TriMesh input = bumpySphere(3);
  const SemiRegularMesh sr = detected(input);
  for (const auto& [name, partition] : partitionsOf(sr)) {
    INFO(name);
    const std::vector<uint8_t> file = encodedWith(sr, partition);
    BundleDecoder d = openWithBase(file);
    for (uint32_t s = 0; s < d.streamCount(); ++s) feedWhole(d, file, s);
    MeshRequest request;
    for (uint32_t p = 0; p < d.index().patches.size(); ++p) request.patchDepth.push_back(int(p % 4));
    auto mesh = d.mesh(request);
    REQUIRE(mesh.ok());
    CHECK(openEdges(mesh->mesh.triangles) == 0);
  }
}

TEST_CASE("segmentation rules and the adaptive filter choice encode and decode", "[bundle][patch]") {
  const TriMesh input = bumpySphere(3);
  const SemiRegularMesh sr = detected(input);
  for (const Segmentation s : {Segmentation::kRule1, Segmentation::kRule2}) {
    EncodeOptions options;
    options.segmentation = s;
    EncodeReport plain, adaptive;
    auto file = encodeBundle(sr, options, {}, &plain);
    REQUIRE(file.ok());
    CHECK(plain.patches >= 1);
    options.adaptive = true;
    auto best = encodeBundle(sr, options, {}, &adaptive);
    REQUIRE(best.ok());
    CHECK(adaptive.fullStreamBytes <= plain.fullStreamBytes);
    auto mesh = decodeBundleFile(*best);
    REQUIRE(mesh.ok());
    CHECK(psnr(input, *mesh) > 60);
  }
}

TEST_CASE("the adaptive chain merges neighbours that chose the same filter and keeps the others' borders",
          "[bundle][patch]") {
  // Faceted above z = 0, smooth below, in quarters.
  TriMesh input;
  const SemiRegularMesh sr = facetedAbove(0, &input);
  const std::vector<uint32_t> partition = quarters(sr);
  EncodeOptions options;
  options.partition = &partition;
  EncodeReport plain, adaptive;
  auto fixedFilter = encodeBundle(sr, options, {}, &plain);
  REQUIRE(fixedFilter.ok());
  REQUIRE(plain.patches == 4);
  options.adaptive = true;
  auto file = encodeBundle(sr, options, {}, &adaptive);
  REQUIRE(file.ok());
  // The faceted quarters chose the linear filter and merged, as did the smooth ones.
  CHECK(adaptive.patches == 2);
  CHECK(adaptive.seams == 1);
  CHECK(adaptive.fullStreamBytes < plain.fullStreamBytes);
  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  REQUIRE(index->patches.size() == 2);
  CHECK(index->patches[0].filter != index->patches[1].filter);
  auto mesh = decodeBundleFile(*file);
  REQUIRE(mesh.ok());
  CHECK(psnr(input, *mesh) > 60);
  // Both filters' patches together beat one patch of either filter.
  for (const WaveletFilter f : {WaveletFilter::kButterfly, WaveletFilter::kLinear}) {
    EncodeOptions one;
    one.filter = f;
    auto single = encodeBundle(sr, one);
    REQUIRE(single.ok());
    CHECK(file->size() < single->size());
  }

  // One filter chosen everywhere (the bumpy sphere: a midpoint moved along its radius,
  // which the linear filter's details follow) merges every patch: the global chain's
  // bundle with that filter, byte for byte.
  const SemiRegularMesh bumpy = detected(bumpySphere(3));
  EncodeOptions rule1;
  rule1.segmentation = Segmentation::kRule1;
  rule1.patchSizes.minFaces = 2;  // the segmentation's patches (automatic: one, so small)
  rule1.adaptive = true;
  auto merged = encodeBundle(bumpy, rule1, {}, &adaptive);
  REQUIRE(merged.ok());
  CHECK(adaptive.patches == 1);
  auto mergedIndex = readBundleIndex(merged->data(), merged->size());
  REQUIRE(mergedIndex.ok());
  EncodeOptions global;
  global.filter = WaveletFilter(mergedIndex->patches[0].filter);
  auto one = encodeBundle(bumpy, global);
  REQUIRE(one.ok());
  CHECK(*merged == *one);
}

TEST_CASE("the adaptive chain on degenerate partitions encodes, decodes and never grows the bundle",
          "[bundle][patch]") {
  const TriMesh input = bumpySphere(3);
  const SemiRegularMesh sr = detected(input);
  for (const auto& [name, partition] : partitionsOf(sr)) {
    INFO(name);
    EncodeOptions options;
    options.partition = &partition;
    auto plain = encodeBundle(sr, options);
    REQUIRE(plain.ok());
    options.adaptive = true;
    EncodeReport report;
    auto file = encodeBundle(sr, options, {}, &report);
    REQUIRE(file.ok());
    CHECK(file->size() <= plain->size());
    // The bumpy sphere takes one filter everywhere: every partition merges into one patch.
    CHECK(report.patches == 1);
    auto mesh = decodeBundleFile(*file);
    REQUIRE(mesh.ok());
    CHECK(openEdges(mesh->triangles) == 0);
    CHECK(psnr(input, *mesh) > 60);
  }
}

TEST_CASE("the adaptive chain keeps one patch, of the cheaper filter, when that beats patches of both",
          "[bundle][patch]") {
  // The faceted icosahedron in quarters again: at a coarse step the border's seam and
  // records cost more than a filter loses on the other's part. Faceted above z = -0.4 at a step of 2^-7: one Butterfly
  // patch beats the two patches of both filters, and one linear patch beats that (an encoder stopping at the first
  // single that wins keeps 42 bytes too many). Above z = 0.5 at 2^-8: one Butterfly patch.
  // Each quartered partition first merges into two patches, one of each filter.
  struct Case {
    double zc, step;
    WaveletFilter expected;
  };
  for (const Case& c :
       {Case{-0.4, 1.0 / (1 << 7), WaveletFilter::kLinear}, Case{0.5, 1.0 / (1 << 8), WaveletFilter::kButterfly}}) {
    const double zc = c.zc;
    const WaveletFilter expected = c.expected;
    INFO("faceted above z = " << zc);
    TriMesh input;
    const SemiRegularMesh sr = facetedAbove(zc, &input);
    const std::vector<uint32_t> partition = quarters(sr);
    EncodeOptions options;
    options.partition = &partition;
    options.relativeStep = c.step;
    options.adaptive = true;
    EncodeReport report;
    auto file = encodeBundle(sr, options, {}, &report);
    REQUIRE(file.ok());
    CHECK(report.patches == 1);
    bool split = false, single = false;
    for (const std::string& note : report.notes) {
      split = split || note.find("merged into 2") != std::string::npos;
      single = single || note.find("one patch of the") != std::string::npos;
    }
    CHECK(split);
    CHECK(single);
    // Byte for byte the global chain with the cheaper filter, smaller than the other one.
    EncodeOptions one;
    one.relativeStep = options.relativeStep;
    one.filter = expected;
    auto cheaper = encodeBundle(sr, one);
    one.filter = expected == WaveletFilter::kLinear ? WaveletFilter::kButterfly : WaveletFilter::kLinear;
    auto dearer = encodeBundle(sr, one);
    REQUIRE(cheaper.ok());
    REQUIRE(dearer.ok());
    CHECK(*file == *cheaper);
    CHECK(file->size() < dearer->size());
    auto mesh = decodeBundleFile(*file);
    REQUIRE(mesh.ok());
    CHECK(openEdges(mesh->triangles) == 0);
  }
}

TEST_CASE("the encoder's automatic patches keep 16,384 faces of the finest level each", "[bundle][patch]") {
  // The least size in base faces: the segmentation's base faces / 64 (at least 2), and
  // the finest level's floor.
  const TriMesh ico = test::bumpySphere(0), fine = test::bumpySphere(2);
  auto h = Hierarchy::build(uint32_t(ico.positions.size()), ico.triangles, 3);
  REQUIRE(h.ok());
  CHECK(encode::minPatchBaseFaces(*h) == 256);  // 16384 / 4^3
  h = Hierarchy::build(uint32_t(ico.positions.size()), ico.triangles, 7);
  REQUIRE(h.ok());
  CHECK(encode::minPatchBaseFaces(*h) == 2);  // 16384 / 4^7 = 1
  h = Hierarchy::build(uint32_t(fine.positions.size()), fine.triangles, 5);
  REQUIRE(h.ok());
  CHECK(encode::minPatchBaseFaces(*h) == 16);  // 320 / 64 = 5 < 16384 / 4^5

  // A small mesh codes as one patch by default: its stream and index are those of a
  // bundle whose patches were merged by hand, and smaller than the segmentation's.
  const SemiRegularMesh bumpy = detected(test::bumpySphere(4));
  EncodeOptions automatic;
  automatic.segmentation = Segmentation::kRule1;
  EncodeReport one, split;
  auto small = encodeBundle(bumpy, automatic, {}, &one);
  REQUIRE(small.ok());
  CHECK(one.patches == 1);
  EncodeOptions segmented = automatic;
  segmented.patchSizes.minFaces = 2;
  auto large = encodeBundle(bumpy, segmented, {}, &split);
  REQUIRE(large.ok());
  REQUIRE(split.patches > 1);
  CHECK(small->size() < large->size());
}
