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
  index.chunks = {{ChunkKind::kBase, 0x11111111u, 0, 100}, {ChunkKind::kPatchStream, 0x22222222u, 0, 5000}};
  PatchRecord patch;
  patch.chunk = 1;
  patch.filter = 1;
  patch.normalShift = 2;
  patch.flags = kPatchStreamComplete;
  patch.step = 0.001;
  patch.boxMin = {-1, -2, -3};
  patch.boxMax = {1, 2, 3};
  patch.truncation = {{10, 0.5f}, {100, 0.05f}, {5000, 0.001f}};
  index.patches = {patch};
  const size_t header = writeBundleHeaderAndIndex(index).size();
  index.chunks[0].offset = header;
  index.chunks[1].offset = header + 100;
  index.fileSize = header + 5100;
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
  REQUIRE(back->chunks.size() == 2);
  CHECK(back->chunks[1].crc32 == 0x22222222u);
  CHECK(back->chunks[1].offset == index.chunks[1].offset);
  REQUIRE(back->patches.size() == 1);
  CHECK(back->patches[0].filter == 1);
  CHECK(back->patches[0].flags == kPatchStreamComplete);
  CHECK(back->patches[0].step == 0.001);
  REQUIRE(back->patches[0].truncation.size() == 3);
  CHECK(back->patches[0].truncation[1].bytes == 100);
  CHECK(back->patches[0].truncation[1].rmsError == 0.05f);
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
  b[4] = 2;  // major version 2
  reseal(&b);
  CHECK_THAT(message(b), Catch::Contains("version 2"));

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
  const size_t header = writeBundleHeaderAndIndex(index).size();
  index.chunks[0].offset = header;
  index.chunks[1].offset = header + 100;
  index.fileSize = header + 5100;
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
  CHECK(back->patches.size() == 1);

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
