// The global codec end to end: encodeBundle, then decodeBundleFile / BundleDecoder.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "encode_test_util.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/metric.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

using test::bumpySphere;
using test::detected;
using test::psnr;

}  // namespace

TEST_CASE("whole bundle decodes close to the input, as estimated", "[bundle][codec]") {
  const TriMesh input = bumpySphere(4);
  EncodeSource source;
  source.reference = &input;
  EncodeReport report;
  auto file = encodeBundle(detected(input), EncodeOptions{}, source, &report);
  REQUIRE(file.ok());
  CHECK(report.bundleBytes == file->size());
  CHECK(report.streamBytes == report.fullStreamBytes);
  CHECK(report.headerBytes + report.baseBytes + report.streamBytes == file->size());

  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  CHECK(index->levels == 4);
  CHECK(index->baseVertices == 12);
  CHECK(index->inputVertices == input.positions.size());
  CHECK((index->patches[0].flags & kStreamComplete) != 0);

  DecodeReport decodeReport;
  auto mesh = decodeBundleFile(*file, UINT64_MAX, -1, &decodeReport);
  REQUIRE(mesh.ok());
  CHECK(decodeReport.bytesUsed == file->size());
  CHECK(mesh->positions.size() == input.positions.size());
  CHECK(mesh->triangles.size() == input.triangles.size());
  const double measured = psnr(input, *mesh);
  CHECK(measured > 80.0);
  CHECK(std::abs(measured - report.estimatedPsnr) < 3.0);

  // Depth-limited decoding gives the coarser level.
  auto coarse = decodeBundleFile(*file, UINT64_MAX, 2);
  REQUIRE(coarse.ok());
  CHECK(coarse->triangles.size() == 20u * 16u);
}

TEST_CASE("prefixes of a bundle decode, and more bytes give less error", "[bundle][codec]") {
  const TriMesh input = bumpySphere(4);
  auto file = encodeBundle(detected(input), {});
  REQUIRE(file.ok());
  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  const uint64_t streamStart = index->chunks[1].offset;

  auto tooShort = decodeBundleFile(*file, 20);
  REQUIRE_FALSE(tooShort.ok());
  CHECK_THAT(tooShort.status().message(), Catch::Contains("header"));
  auto noBase = decodeBundleFile(*file, streamStart - 1);
  REQUIRE_FALSE(noBase.ok());
  CHECK_THAT(noBase.status().message(), Catch::Contains("base mesh"));

  std::vector<double> quality;
  for (double f : {0.0, 0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0}) {
    const uint64_t n = streamStart + uint64_t(f * double(file->size() - streamStart));
    auto mesh = decodeBundleFile(*file, n);
    REQUIRE(mesh.ok());
    quality.push_back(psnr(input, *mesh));
  }
  int worse = 0;
  for (size_t i = 1; i < quality.size(); ++i) worse += quality[i] < quality[i - 1] - 0.5;
  CHECK(worse == 0);
  CHECK(quality.back() > quality.front() + 30.0);
}

TEST_CASE("each truncation point's bound holds the displacement a decode stopped there still lacks",
          "[bundle][codec]") {
  const TriMesh input = bumpySphere(4);
  auto file = encodeBundle(detected(input), {});  // one patch: one stream
  REQUIRE(file.ok());
  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  REQUIRE(index->streamCount() == 1);
  const auto& table = index->patches[0].truncation;
  const uint64_t streamStart = index->chunks[1].offset;
  auto full = decodeBundleFile(*file);
  REQUIRE(full.ok());
  const double diagonal = (boundingBox(full->positions).max - boundingBox(full->positions).min).norm();
  CHECK(table.front().maxError > 1e-3 * diagonal);  // nothing decoded: the details are missing
  CHECK(table.back().maxError == 0);
  std::vector<double> largest(table.size(), 0);
  for (size_t i = 0; i < table.size(); ++i) {
    if (i > 0) CHECK(table[i].maxError <= table[i - 1].maxError);
    CHECK(table[i].maxError >= (i + 1 < table.size() ? table[i].rmsError : 0));
    auto cut = decodeBundleFile(*file, streamStart + table[i].bytes);
    REQUIRE(cut.ok());
    for (size_t v = 0; v < cut->positions.size(); ++v)
      largest[i] = std::max(largest[i], (cut->positions[v] - full->positions[v]).norm());
    CHECK(largest[i] <= double(table[i].maxError) * 1.0001 + 1e-12);
  }
  // A bound, not far above what a decode stopped there or later lacks: within a step of
  // its stored grid (8 codes of a linear 32-code mantissa: x1.25 at most), or the RMS.
  for (size_t i = table.size(); i-- > 1;) largest[i - 1] = std::max(largest[i - 1], largest[i]);
  for (size_t i = 0; i < table.size(); ++i) {
    INFO("point " << i << " of " << table.size() << " at " << table[i].bytes << " B, largest " << largest[i]);
    CHECK(double(table[i].maxError) <= std::max(largest[i] * 1.25, double(table[i].rmsError)) + 1e-12);
  }
}

TEST_CASE("a stream fed in random pieces decodes bit-identically", "[bundle][codec]") {
  const TriMesh input = bumpySphere(3);
  auto file = encodeBundle(detected(input), {});
  REQUIRE(file.ok());
  auto whole = decodeBundleFile(*file);
  REQUIRE(whole.ok());

  auto decoder = BundleDecoder::open(file->data(), file->size());
  REQUIRE(decoder.ok());
  const ChunkRecord base = decoder->index().chunks[0];
  const ChunkRecord stream = decoder->index().chunks[1];
  auto baseMesh = decodeBaseChunk(file->data() + base.offset, size_t(base.length));
  REQUIRE(baseMesh.ok());
  REQUIRE(decoder->setBaseMesh(*baseMesh).ok());
  std::mt19937 rng(5);
  uint64_t at = 0;
  bool previewed = false;
  while (at < stream.length) {
    const uint64_t n = std::min<uint64_t>(stream.length - at, 1 + rng() % 97);
    REQUIRE(decoder->feedStream(0, file->data() + stream.offset + at, size_t(n)).ok());
    at += n;
    if (!previewed && at > stream.length / 2) {  // synthesis on demand mid-stream
      auto partial = decoder->mesh();
      REQUIRE(partial.ok());
      CHECK(partial->positions.size() == whole->positions.size());
      previewed = true;
    }
  }
  REQUIRE(decoder->finishStream(0).ok());
  auto pieces = decoder->mesh();
  REQUIRE(pieces.ok());
  CHECK(pieces->positions == whole->positions);
  CHECK(decoder->feedStream(0, file->data(), 1).message().find("more bytes") != std::string::npos);
}

TEST_CASE("rate targets: bytes, bits per vertex, PSNR", "[bundle][codec]") {
  const TriMesh input = bumpySphere(4);
  const SemiRegularMesh sr = detected(input);

  EncodeOptions bytes;
  bytes.targetBytes = 3000;
  EncodeReport report;
  auto cut = encodeBundle(sr, bytes, {}, &report);
  REQUIRE(cut.ok());
  CHECK(cut->size() <= 3000);
  CHECK(cut->size() > 2800);
  CHECK(report.streamBytes < report.fullStreamBytes);
  auto index = readBundleIndex(cut->data(), cut->size());
  REQUIRE(index.ok());
  CHECK((index->patches[0].flags & kStreamComplete) == 0);
  CHECK(index->patches[0].truncation.back().bytes == index->chunks[1].length);
  auto decoded = decodeBundleFile(*cut);
  REQUIRE(decoded.ok());

  EncodeOptions bpv;
  bpv.targetBpv = 8.0;
  auto byBpv = encodeBundle(sr, bpv);
  REQUIRE(byBpv.ok());
  CHECK(byBpv->size() * 8.0 / double(input.positions.size()) <= 8.0);

  EncodeOptions quality;
  quality.targetPsnr = 60;
  EncodeSource source;
  source.reference = &input;
  auto byPsnr = encodeBundle(sr, quality, source, &report);
  REQUIRE(byPsnr.ok());
  auto mesh = decodeBundleFile(*byPsnr);
  REQUIRE(mesh.ok());
  CHECK(psnr(input, *mesh) >= 60.0);
  CHECK(report.measuredPsnr >= 60.0);
  CHECK(byPsnr->size() < encodeBundle(sr, {})->size());

  EncodeOptions tiny;
  tiny.targetBytes = 50;
  auto refused = encodeBundle(sr, tiny);
  REQUIRE_FALSE(refused.ok());
  CHECK_THAT(refused.status().message(), Catch::Contains("does not hold"));
  EncodeOptions two;
  two.targetBytes = 1000;
  two.targetPsnr = 50;
  CHECK_FALSE(encodeBundle(sr, two).ok());
}

TEST_CASE("a damaged stream costs only its patch; a damaged base is an error", "[bundle][codec]") {
  const TriMesh input = bumpySphere(3);
  auto file = encodeBundle(detected(input), {});
  REQUIRE(file.ok());
  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  const uint64_t streamStart = index->chunks[1].offset;
  auto baseOnly = decodeBundleFile(*file, streamStart);  // what a client has before any stream byte
  REQUIRE(baseOnly.ok());

  std::vector<uint8_t> stream = *file;
  stream[streamStart + index->chunks[1].length / 2] ^= 0x10;
  DecodeReport report;
  auto damaged = decodeBundleFile(stream, UINT64_MAX, -1, &report);
  REQUIRE(damaged.ok());
  REQUIRE(report.damagedStreams == std::vector<uint32_t>{0});
  REQUIRE(report.notes.size() == 1);
  CHECK_THAT(report.notes[0], Catch::Contains("CRC"));
  CHECK(damaged->positions == baseOnly->positions);

  std::vector<uint8_t> base = *file;
  base[index->chunks[0].offset + 12] ^= 0x01;
  auto noBase = decodeBundleFile(base);
  REQUIRE_FALSE(noBase.ok());
  CHECK_THAT(noBase.status().message(), Catch::Contains("base chunk: CRC"));
}

TEST_CASE("faults: every truncation and sampled bit flips of a small bundle", "[bundle][codec][faults]") {
  const TriMesh input = test::midpointSubdivide(test::icosahedron(), 2);
  TriMesh bumpy = input;
  for (Vec3& p : bumpy.positions) p *= 1.0 + 0.05 * std::sin(7 * p.x()) * std::cos(5 * p.y());
  EncodeOptions options;
  options.relativeStep = 1.0 / 1024;
  auto file = encodeBundle(detected(bumpy), options);
  REQUIRE(file.ok());
  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  const uint64_t streamStart = index->chunks[1].offset;
  auto whole = decodeBundleFile(*file);
  REQUIRE(whole.ok());

  // A truncated file is a prefix: it decodes as that prefix once the base is complete.
  std::vector<double> errors;
  for (size_t n = 0; n <= file->size(); ++n) {
    std::vector<uint8_t> cut(file->begin(), file->begin() + n);
    DecodeReport report;
    auto mesh = decodeBundleFile(cut, UINT64_MAX, -1, &report);
    if (n < streamStart) {
      REQUIRE_FALSE(mesh.ok());
      CHECK_FALSE(mesh.status().message().empty());
      continue;
    }
    INFO("prefix of " << n << " bytes: " << (mesh.ok() ? "" : mesh.status().message()));
    REQUIRE(mesh.ok());
    CHECK(report.damagedStreams.empty());
    auto asPrefix = decodeBundleFile(*file, n);
    REQUIRE(asPrefix.ok());
    CHECK(mesh->positions == asPrefix->positions);
  }

  // Single bit flips: an error naming the damage (header, index, base) or a surface
  // with the stream reported damaged; never a crash.
  for (size_t at = 0; at < file->size(); at += 7) {
    std::vector<uint8_t> flipped = *file;
    flipped[at] ^= uint8_t(1u << (at % 8));
    DecodeReport report;
    auto mesh = decodeBundleFile(flipped, UINT64_MAX, -1, &report);
    if (at < streamStart) {
      CHECK_FALSE(mesh.ok());
    } else {
      REQUIRE(mesh.ok());
      CHECK(report.damagedStreams == std::vector<uint32_t>{0});
    }
  }
}

TEST_CASE("hostile meshes: a clear error, never a crash", "[bundle][codec][faults]") {
  // Every vertex at one point: zero area everywhere.
  TriMesh flat = test::midpointSubdivide(test::icosahedron(), 2);
  for (Vec3& p : flat.positions) p = Vec3(1, 2, 3);
  auto sr = detectSubdivision(flat);
  REQUIRE(sr.ok());
  auto r = encodeBundle(*sr, {});
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.status().message(), Catch::Contains("no extent"));
  // A million duplicate vertices, most of them unused: refused by name.
  TriMesh crowd = flat;
  crowd.positions.resize(1000000, Vec3(1, 2, 3));
  auto crowded = detectSubdivision(crowd);
  REQUIRE_FALSE(crowded.ok());
  CHECK_THAT(crowded.status().message(), Catch::Contains("not used"));
  // A huge level count is refused before anything is built.
  SemiRegularMesh deep = *sr;
  deep.levels = 13;
  CHECK_FALSE(encodeBundle(deep, {}).ok());
}

TEST_CASE("a mesh without levels is refused", "[bundle][codec]") {
  auto sr = detectSubdivision(test::uvSphere(6, 9));
  REQUIRE(sr.ok());
  auto r = encodeBundle(*sr, {});
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.status().message(), Catch::Contains("no subdivision levels"));
}

TEST_CASE("a bundle declaring a huge hierarchy is refused before allocating", "[bundle][codec][faults]") {
  const TriMesh input = bumpySphere(2);
  auto file = encodeBundle(detected(input), {});
  REQUIRE(file.ok());
  auto index = readBundleIndex(file->data(), file->size());
  REQUIRE(index.ok());
  BundleIndex forged = *index;
  forged.baseFaces = 0x7fffffffu;  // 2^31 faces at level 2 (its partition cannot fit)
  std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(forged);
  CHECK_FALSE(BundleDecoder::open(bytes.data(), bytes.size()).ok());
  forged = *index;
  forged.levels = 12;  // 20 * 4^12 faces
  bytes = writeBundleHeaderAndIndex(forged);
  auto opened = BundleDecoder::open(bytes.data(), bytes.size());
  REQUIRE_FALSE(opened.ok());
  CHECK_THAT(opened.status().message(), Catch::Contains("more than this decoder holds"));
}

TEST_CASE("base vertices closer than the Draco step: more bits, a note, a faithful decode", "[bundle][codec]") {
  // Two spheres, the second's vertex 0 a hundred-thousandth from the first's vertex 3.
  const TriMesh two = test::midpointSubdivide(test::touchingIcosahedra(1e-5), 2);
  const SemiRegularMesh sr = detected(two);
  REQUIRE(sr.baseVertexCount == 24);
  EncodeReport report;
  EncodeOptions twelveBits;
  twelveBits.basePositionBits = 12;  // by default the fidelity asks for more
  auto file = encodeBundle(sr, twelveBits, {}, &report);
  REQUIRE(file.ok());
  REQUIRE(report.notes.size() == 1);
  CHECK_THAT(report.notes[0], Catch::StartsWith("base mesh: at 12 Draco position bits, 1 of its vertices would land on "
                                                "others closer than a step; coded with"));
  auto base = decodeBundleFile(*file, UINT64_MAX, 0);
  REQUIRE(base.ok());
  REQUIRE(base->positions.size() == 24);
  double closest = 1e9;
  for (size_t i = 0; i < 24; ++i)
    for (size_t j = i + 1; j < 24; ++j) closest = std::min(closest, (base->positions[i] - base->positions[j]).norm());
  CHECK(closest > 0);     // apart, by about a step of the bits taken
  CHECK(closest < 1e-3);  // a step of 12 bits
  auto whole = decodeBundleFile(*file);
  REQUIRE(whole.ok());
  CHECK(psnr(two, *whole) > 80);
}

TEST_CASE("base vertices at one place (a split vertex's copies) code at the asked bits", "[bundle][codec]") {
  const TriMesh two = test::midpointSubdivide(test::touchingIcosahedra(0.0), 2);
  EncodeReport report;
  auto file = encodeBundle(detected(two), {}, {}, &report);
  REQUIRE(file.ok());
  CHECK(report.notes.empty());
  auto whole = decodeBundleFile(*file);
  REQUIRE(whole.ok());
  CHECK(psnr(two, *whole) > 80);
}

TEST_CASE("progress names the encoder's stages in order; the bundle is the same without it", "[bundle][codec]") {
  const SemiRegularMesh sr = detected(bumpySphere(3));
  std::vector<Stage> stages;
  std::vector<std::pair<Stage, double>> calls;
  EncodeOptions o;
  o.progress = [&](Stage stage, double fraction) {
    if (calls.empty() || calls.back().first != stage) stages.push_back(stage);
    calls.push_back({stage, fraction});
  };
  auto with = encodeBundle(sr, o);
  REQUIRE(with.ok());
  CHECK(stages == std::vector<Stage>{Stage::kBaseCoding, Stage::kPartition, Stage::kStreamCoding, Stage::kCalibration,
                                     Stage::kRateControl, Stage::kAssembly});
  for (size_t i = 1; i < calls.size(); ++i)
    if (calls[i].first == calls[i - 1].first) CHECK(calls[i].second > calls[i - 1].second);
  CHECK(calls.back() == std::pair<Stage, double>{Stage::kAssembly, 1.0});
  auto without = encodeBundle(sr, {});
  REQUIRE(without.ok());
  CHECK(*with == *without);
}
