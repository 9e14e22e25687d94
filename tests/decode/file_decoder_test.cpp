// The portable whole-file flow (openBundleFile, feedBundleFile, feedSelective): what the
// WebAssembly module runs with Draco's JavaScript decoder in place of libdraco.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "encode/encode_test_util.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"

using namespace patchwave;
using test::bumpySphere;
using test::detected;

namespace {

std::vector<uint8_t> sampleBundle(Segmentation segmentation) {
  EncodeOptions options;
  options.segmentation = segmentation;
  options.patchSizes.minFaces = 0;
  auto file = encodeBundle(detected(bumpySphere(3)), options);
  REQUIRE(file.ok());
  return std::move(file).value();
}

// openBundleFile + the base through libdraco, as a caller of the portable flow does.
OpenedFile openWithBase(const std::vector<uint8_t>& file, size_t size) {
  auto opened = openBundleFile(file.data(), size);
  REQUIRE(opened.ok());
  auto base = decodeBaseChunk(file.data() + opened->decoder.index().chunks[0].offset,
                              size_t(opened->decoder.index().chunks[0].length));
  REQUIRE(base.ok());
  REQUIRE(opened->decoder.setBaseMesh(*base).ok());
  return std::move(opened).value();
}

}  // namespace

TEST_CASE("openBundleFile gives the base chunk's Draco bytes, or says what is missing", "[decode]") {
  const std::vector<uint8_t> file = sampleBundle(Segmentation::kOnePatch);
  auto opened = openBundleFile(file.data(), file.size());
  REQUIRE(opened.ok());
  const ChunkRecord& base = opened->decoder.index().chunks[0];
  CHECK(opened->baseDraco.data == file.data() + base.offset + kBaseChunkHeaderSize);
  CHECK(opened->baseDraco.size == base.length - kBaseChunkHeaderSize);
  CHECK_FALSE(opened->decoder.hasBase());

  auto tooShort = openBundleFile(file.data(), 20);
  REQUIRE_FALSE(tooShort.ok());
  CHECK_THAT(tooShort.status().message(), Catch::Contains("bundle header"));
  auto noBase = openBundleFile(file.data(), size_t(base.offset + base.length - 1));
  REQUIRE_FALSE(noBase.ok());
  CHECK_THAT(noBase.status().message(), Catch::Contains("do not hold the base mesh"));

  std::vector<uint8_t> damaged = file;
  damaged[size_t(base.offset + base.length - 1)] ^= 0x40;
  auto badCrc = openBundleFile(damaged.data(), damaged.size());
  REQUIRE_FALSE(badCrc.ok());
  CHECK(badCrc.status().message() == "base chunk: CRC mismatch");
}

TEST_CASE("feedBundleFile decodes what decodeBundleFile does, whole and as a prefix", "[decode]") {
  const std::vector<uint8_t> file = sampleBundle(Segmentation::kRule1);
  for (const size_t size : {file.size(), file.size() - file.size() / 3}) {
    OpenedFile opened = openWithBase(file, size);
    DecodeReport report;
    REQUIRE(feedBundleFile(&opened.decoder, file.data(), size, &report).ok());
    CHECK(report.bytesUsed == size);
    CHECK(report.damagedStreams.empty());
    auto mesh = opened.decoder.mesh();
    auto native = decodeBundleFile(file, size);
    REQUIRE(mesh.ok());
    REQUIRE(native.ok());
    CHECK(mesh->positions == native->positions);
    CHECK(mesh->triangles == native->triangles);
  }
}

TEST_CASE("feedBundleFile drops a damaged stream and reports it by its stream name", "[decode][faults]") {
  std::vector<uint8_t> file = sampleBundle(Segmentation::kRule1);
  auto index = readBundleIndex(file.data(), file.size());
  REQUIRE(index.ok());
  REQUIRE(index->streamCount() > 1);
  const uint32_t damaged = index->streamCount() - 1;  // a seam's stream when there are seams
  const ChunkRecord& chunk = index->chunks[index->stream(damaged).chunk];
  file[size_t(chunk.offset)] ^= 0x01;
  OpenedFile opened = openWithBase(file, file.size());
  DecodeReport report;
  REQUIRE(feedBundleFile(&opened.decoder, file.data(), file.size(), &report).ok());
  REQUIRE(report.damagedStreams == std::vector<uint32_t>{damaged});
  REQUIRE(report.notes.size() == 1);
  CHECK(report.notes[0].rfind(index->streamName(damaged) + " (chunk ", 0) == 0);
  CHECK_FALSE(opened.decoder.finished(damaged));
  CHECK(opened.decoder.bytesReceived(damaged) == 0);
}

TEST_CASE("feedSelective spends a budget in the fetch order and refuses one below the fixed bytes", "[decode]") {
  const std::vector<uint8_t> file = sampleBundle(Segmentation::kRule1);
  OpenedFile opened = openWithBase(file, file.size());
  const uint64_t fixed = fixedBundleBytes(opened.decoder.index());
  SelectiveDecode request;
  request.bytes = fixed - 1;
  CHECK_FALSE(feedSelective(&opened.decoder, file.data(), request).ok());

  request.bytes = fixed + (file.size() - fixed) / 2;
  DecodeReport report;
  auto depths = feedSelective(&opened.decoder, file.data(), request, &report);
  REQUIRE(depths.ok());
  CHECK(report.bytesUsed == request.bytes);
  const std::vector<uint64_t> grants = fetchGrants(opened.decoder.index(), request.bytes - fixed);
  for (uint32_t s = 0; s < opened.decoder.streamCount(); ++s) CHECK(opened.decoder.bytesReceived(s) == grants[s]);
  auto mesh = opened.decoder.mesh(*depths);
  auto native = decodeBundleSelective(file, request);
  REQUIRE(mesh.ok());
  REQUIRE(native.ok());
  CHECK(mesh->mesh.positions == native->mesh.positions);

  request.roi = {uint32_t(opened.decoder.index().patches.size())};
  CHECK_FALSE(feedSelective(&opened.decoder, file.data(), request).ok());
}
