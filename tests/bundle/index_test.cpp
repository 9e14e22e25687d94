#include <catch2/catch.hpp>

#include <cstring>

#include "core/crc32.h"
#include "patchwave/bundle.h"

using namespace patchwave;

namespace {

BundleIndex sampleIndex() {
  BundleIndex index;
  index.inputVertices = 1234;
  index.inputFaces = 2460;
  index.baseVertices = 12;
  index.baseFaces = 20;
  index.levels = 4;
  index.boxMin = {-1, -2, -3};
  index.boxMax = {1, 2, 3};
  index.remeshRms = 1e-4;
  index.chunks = {{ChunkKind::kBase, 0x11111111u, 0, 100},
                  {ChunkKind::kPatchStream, 0x22222222u, 0, 5000},
                  {ChunkKind::kPatchStream, 0x33333333u, 0, 300},
                  {ChunkKind::kSeamStream, 0x44444444u, 0, 200}};
  PatchRecord patch;
  patch.chunk = 1;
  patch.filter = 1;
  patch.normalShift = 2;
  patch.flags = kPatchStreamComplete;
  patch.step = 0.001;
  patch.boxMin = {-1, -2, -3};
  patch.boxMax = {1, 2, 3};
  patch.truncation = {{10, 0.5f}, {100, 0.05f}, {5000, 0.001f}};
  PatchRecord second = patch;
  second.chunk = 2;
  second.cluster = 1;
  second.truncation = {{300, 0.01f}};
  PatchRecord seam = patch;
  seam.chunk = 3;
  seam.patches = {0, 1};
  seam.truncation = {{4, 0.2f}, {200, 0.002f}};
  index.patches = {patch, second};
  index.seams = {seam};
  index.patchOfBaseFace.assign(20, 0);
  for (uint32_t f = 10; f < 20; ++f) index.patchOfBaseFace[f] = 1;
  index.fetchOrder = {{0, 100}, {2, 200}, {1, 300}, {0, 5000}};
  index.extensions = {{0x41424344u, {1, 2, 3}}};
  const size_t header = writeBundleHeaderAndIndex(index).size();
  index.chunks[0].offset = header;
  index.chunks[1].offset = header + 100;
  index.chunks[2].offset = header + 5100;
  index.chunks[3].offset = header + 5400;
  index.fileSize = header + 5600;
  return index;
}

// Rewrites the header's index CRC and its own CRC after a test edits the index bytes.
void reseal(std::vector<uint8_t>* bytes) {
  const uint32_t indexCrc = crc32(bytes->data() + kBundleHeaderSize, bytes->size() - kBundleHeaderSize);
  std::memcpy(bytes->data() + 16, &indexCrc, 4);
  const uint32_t headerCrc = crc32(bytes->data(), kBundleHeaderSize - 4);
  std::memcpy(bytes->data() + 28, &headerCrc, 4);
}

}  // namespace

TEST_CASE("index round trip", "[bundle]") {
  const BundleIndex index = sampleIndex();
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto size = bundleHeaderAndIndexSize(bytes.data(), kBundleHeaderSize);
  REQUIRE(size.ok());
  CHECK(*size == bytes.size());
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  CHECK(back->inputVertices == 1234);
  CHECK(back->levels == 4);
  CHECK(back->boxMax[2] == 3.0);
  CHECK(back->remeshRms == 1e-4);
  REQUIRE(back->chunks.size() == 4);
  CHECK(back->chunks[1].crc32 == 0x22222222u);
  CHECK(back->chunks[1].offset == index.chunks[1].offset);
  REQUIRE(back->patches.size() == 2);
  CHECK(back->patches[0].filter == 1);
  CHECK(back->patches[0].flags == kPatchStreamComplete);
  CHECK(back->patches[0].step == 0.001);
  REQUIRE(back->patches[0].truncation.size() == 3);
  CHECK(back->patches[0].truncation[1].bytes == 100);
  CHECK(back->patches[0].truncation[1].rmsError == 0.05f);
  REQUIRE(back->patches.size() == 2);
  CHECK(back->patches[1].cluster == 1);
  REQUIRE(back->seams.size() == 1);
  CHECK(back->seams[0].patches == std::array<uint32_t, 2>{0, 1});
  CHECK(back->seams[0].truncation[1].bytes == 200);
  CHECK(back->stream(2).chunk == 3);
  CHECK(back->patchOfBaseFace == index.patchOfBaseFace);
  REQUIRE(back->fetchOrder.size() == 4);
  CHECK(back->fetchOrder[1].stream == 2);
  CHECK(back->fetchOrder[3].bytes == 5000);
  REQUIRE(back->extensions.size() == 1);
  CHECK(back->extensions[0].tag == 0x41424344u);
  CHECK(back->extensions[0].bytes == std::vector<uint8_t>{1, 2, 3});
  // Written back unchanged: an unknown section survives a rewrite.
  CHECK(writeBundleHeaderAndIndex(*back) == bytes);
}

TEST_CASE("fetch grants follow the index's order within a budget", "[bundle]") {
  const BundleIndex index = sampleIndex();
  CHECK(fetchGrants(index, 0) == std::vector<uint64_t>{0, 0, 0});
  CHECK(fetchGrants(index, 150) == std::vector<uint64_t>{100, 0, 50});
  CHECK(fetchGrants(index, 1000) == std::vector<uint64_t>{500, 300, 200});
  CHECK(fetchGrants(index, 1u << 20) == std::vector<uint64_t>{5000, 300, 200});
  const std::vector<uint8_t> onlySecond{0, 1, 0};
  CHECK(fetchGrants(index, 1000, &onlySecond) == std::vector<uint64_t>{0, 300, 0});
  CHECK(fixedBundleBytes(index) == index.chunks[0].offset + 100);
}

TEST_CASE("damaged headers and indexes are refused with a reason", "[bundle]") {
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(sampleIndex());
  auto message = [](const std::vector<uint8_t>& b) {
    auto r = readBundleIndex(b.data(), b.size());
    REQUIRE_FALSE(r.ok());
    return r.status().message();
  };
  std::vector<uint8_t> b = good;
  b[0] = 'X';
  CHECK_THAT(message(b), Catch::Contains("magic"));

  b = good;
  b[40] ^= 0xff;  // inside the index
  CHECK_THAT(message(b), Catch::Contains("CRC"));

  b = good;
  b[9] ^= 1;  // flags, covered by the header CRC
  CHECK_THAT(message(b), Catch::Contains("header: CRC"));

  b = good;
  b[4] = 3;  // major version 3
  reseal(&b);
  CHECK_THAT(message(b), Catch::Contains("version 3"));

  b.assign(good.begin(), good.begin() + 20);
  CHECK_THAT(message(b), Catch::Contains("needs 32"));

  b.assign(good.begin(), good.end() - 5);
  CHECK_THAT(message(b), Catch::Contains("header and index need"));

  // An index that claims to be a gigabyte is refused from the header alone.
  b = good;
  const uint32_t huge = 1u << 30;
  std::memcpy(b.data() + 12, &huge, 4);
  reseal(&b);
  auto size = bundleHeaderAndIndexSize(b.data(), b.size());
  REQUIRE_FALSE(size.ok());
  CHECK_THAT(size.status().message(), Catch::Contains("index of"));
}

TEST_CASE("counts and ranges in the index are checked before use", "[bundle]") {
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(sampleIndex());
  auto message = [](const std::vector<uint8_t>& b) {
    auto r = readBundleIndex(b.data(), b.size());
    REQUIRE_FALSE(r.ok());
    return r.status().message();
  };
  const size_t chunkCountAt = kBundleHeaderSize + 88;  // after the mesh description
  std::vector<uint8_t> b = good;
  const uint32_t manyChunks = 0x7fffffffu;
  std::memcpy(b.data() + chunkCountAt, &manyChunks, 4);
  reseal(&b);
  CHECK_THAT(message(b), Catch::Contains("chunks do not fit"));

  // A chunk that runs past the end of the file.
  b = good;
  const uint64_t farLength = uint64_t(1) << 40;
  std::memcpy(b.data() + chunkCountAt + 4 + 24 + 16, &farLength, 8);
  reseal(&b);
  CHECK_THAT(message(b), Catch::Contains("outside the file"));

  BundleIndex bad = sampleIndex();
  bad.patches[0].step = -1;
  std::vector<uint8_t> c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("step"));

  bad = sampleIndex();
  bad.patches[0].chunk = 0;  // the base chunk is not a stream
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("not a patch stream"));

  bad = sampleIndex();
  bad.seams[0].chunk = 2;  // a patch stream
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("not a seam stream"));

  bad = sampleIndex();
  bad.seams[0].patches = {1, 1};
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("seam joins patches 1 and 1"));

  bad = sampleIndex();
  bad.seams[0].patches = {0, 7};
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("seam joins patches 0 and 7"));

  // A base face naming a patch past the count: see the packed patch ids test (one bit
  // for two patches cannot name a third).

  bad = sampleIndex();
  bad.fetchOrder[1].stream = 3;
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("fetch step"));

  bad = sampleIndex();
  bad.fetchOrder[1].bytes = 201;  // past the seam's 200 bytes
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("fetch step"));

  bad = sampleIndex();
  bad.patches[1].truncation = {{301, 0.1f}};
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("past its stream"));

  bad = sampleIndex();
  bad.patches[0].truncation = {{100, 0.1f}, {10, 0.2f}};
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("out of order"));

  bad = sampleIndex();
  bad.patches.clear();
  bad.seams.clear();
  bad.fetchOrder.clear();
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("0 patches"));

  // Counts that claim more records than the index holds.
  b = good;
  const size_t patchCountAt = chunkCountAt + 4 + 4 * 24;
  const uint32_t manySeams = 0x10000000u;
  std::memcpy(b.data() + patchCountAt + 4, &manySeams, 4);
  reseal(&b);
  CHECK_THAT(message(b), Catch::Contains("seams do not fit"));

  bad = sampleIndex();
  bad.levels = 40;
  c = writeBundleHeaderAndIndex(bad);
  CHECK_THAT(message(c), Catch::Contains("levels"));
}

TEST_CASE("every truncation of a header and index fails cleanly", "[bundle]") {
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(sampleIndex());
  for (size_t n = 0; n < good.size(); ++n) {
    auto r = readBundleIndex(good.data(), n);
    CHECK_FALSE(r.ok());
  }
}

TEST_CASE("the remesh extension section round-trips; unknown sections are skipped", "[bundle]") {
  BundleIndex index = sampleIndex();
  index.extensions.clear();
  auto plain = readBundleIndex(writeBundleHeaderAndIndex(index).data(), writeBundleHeaderAndIndex(index).size());
  REQUIRE(plain.ok());
  CHECK_FALSE(plain->hasRemesh);

  index.hasRemesh = true;
  index.remesh.psnr = 81.5;
  index.remesh.inputDiagonal = 2.25;
  index.remesh.normalShare = 0.93f;
  index.remesh.minAngleDegrees = 3.5f;
  index.remesh.flippedFaces = 7;
  index.remesh.repairs = kRepairWelded | kRepairReoriented;
  index.remesh.targetVertices = 4321;
  // The section makes the index longer: chunks move back.
  const uint64_t shift = writeBundleHeaderAndIndex(index).size() - index.chunks[0].offset;
  for (ChunkRecord& c : index.chunks) c.offset += shift;
  index.fileSize += shift;
  std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  REQUIRE(back->hasRemesh);
  CHECK(back->remesh.psnr == 81.5);
  CHECK(back->remesh.inputDiagonal == 2.25);
  CHECK(back->remesh.normalShare == 0.93f);
  CHECK(back->remesh.minAngleDegrees == 3.5f);
  CHECK(back->remesh.flippedFaces == 7);
  CHECK(back->remesh.repairs == (kRepairWelded | kRepairReoriented));
  CHECK(back->remesh.targetVertices == 4321);
  CHECK(back->patches.size() == 2);

  // The section is the index's last 8 + 40 bytes. An unknown tag is skipped; a length
  // past the index is refused.
  const size_t section = bytes.size() - kRemeshSectionSize - 8;
  std::vector<uint8_t> unknown = bytes;
  unknown[section] ^= 0x20;  // another tag
  reseal(&unknown);
  auto fromUnknown = readBundleIndex(unknown.data(), unknown.size());
  REQUIRE(fromUnknown.ok());
  CHECK_FALSE(fromUnknown->hasRemesh);

  std::vector<uint8_t> tooLong = bytes;
  const uint32_t hugeLength = 1000;
  std::memcpy(tooLong.data() + section + 4, &hugeLength, 4);
  reseal(&tooLong);
  auto refused = readBundleIndex(tooLong.data(), tooLong.size());
  REQUIRE_FALSE(refused.ok());
  CHECK_THAT(refused.status().message(), Catch::Contains("extension section"));
}

TEST_CASE("patch ids are packed in the fewest bits: none for one patch", "[bundle]") {
  // An index with `patches` patch streams and no seams; base face f in patch f % patches.
  auto withPatches = [](uint32_t patches, uint32_t baseFaces) {
    BundleIndex index = sampleIndex();
    index.baseFaces = baseFaces;
    index.chunks.resize(1);
    index.patches.assign(patches, sampleIndex().patches[0]);
    for (uint32_t p = 0; p < patches; ++p) {
      index.chunks.push_back({ChunkKind::kPatchStream, p, 0, 5000});
      index.patches[p].chunk = p + 1;
    }
    index.seams.clear();
    index.fetchOrder.clear();
    index.patchOfBaseFace.resize(baseFaces);
    for (uint32_t f = 0; f < baseFaces; ++f) index.patchOfBaseFace[f] = f % patches;
    const size_t header = writeBundleHeaderAndIndex(index).size();
    index.chunks[0].offset = header;
    for (uint32_t p = 0; p < patches; ++p) index.chunks[p + 1].offset = header + 100 + 5000 * p;
    index.fileSize = header + 100 + 5000 * patches;
    return index;
  };
  for (const uint32_t patches : {1u, 2u, 3u, 5u, 16u, 17u, 300u}) {
    INFO(patches << " patches");
    const BundleIndex index = withPatches(patches, 1000);
    const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
    auto back = readBundleIndex(bytes.data(), bytes.size());
    REQUIRE(back.ok());
    CHECK(back->patchOfBaseFace == index.patchOfBaseFace);
    // 1000 more base faces cost exactly 1000 x ceil(log2(patches)) bits.
    const size_t bigger = writeBundleHeaderAndIndex(withPatches(patches, 2000)).size();
    int bits = 0;
    while ((1u << bits) < patches) ++bits;
    CHECK(bigger - bytes.size() == size_t(1000 * bits / 8));
  }

  // The width must be the canonical one; a face naming a patch past the count is refused.
  const BundleIndex three = withPatches(3, 20);
  std::vector<uint8_t> b = writeBundleHeaderAndIndex(three);
  const size_t bitsAt = kBundleHeaderSize + 88 + 4 + three.chunks.size() * 24 + 8;
  REQUIRE(b[bitsAt] == 2);
  b[bitsAt] = 3;
  reseal(&b);
  auto r = readBundleIndex(b.data(), b.size());
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.status().message(), Catch::Contains("patch ids of 3 bits for 3 patches"));
  b = writeBundleHeaderAndIndex(three);
  b[bitsAt + 4] |= 0x03;  // face 0 -> id 3 of 3 patches
  reseal(&b);
  r = readBundleIndex(b.data(), b.size());
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.status().message(), Catch::Contains("names patch 3 of 3"));
}
