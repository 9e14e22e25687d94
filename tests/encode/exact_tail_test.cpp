// The exact tail end to end (FORMAT.md): when the encoder appends it and what it cuts in
// front of it, that it decodes as Draco's own decode of the input, exact-only bundles,
// and that a damaged or missing tail costs only the tail.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

#include "coding/draco_base.h"
#include "core/crc32.h"
#include "encode_test_util.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

using test::bumpySphere;
using test::detected;

// The input the tail is made of: the bumpy sphere, a little rough (what a remesh smooths).
// The semi-regular mesh the tests encode stands for its remesh: a coarser bumpy sphere,
// so that the tail (10,242 vertices at level 5) is large next to the base.
TriMesh roughInput(int levels) {
  TriMesh m = bumpySphere(levels);
  for (size_t v = 0; v < m.positions.size(); ++v) m.positions[v] *= 1.0 + 0.002 * std::sin(double(v) * 12.9898);
  return m;
}

// What the encoder is told of a remesh that reaches `psnr` dB.
EncodeSource remeshedSource(const TriMesh& input, double psnr) {
  EncodeSource source;
  source.reference = &input;
  source.inputVertices = uint32_t(input.positions.size());
  source.inputFaces = uint32_t(input.triangles.size());
  source.hasRemesh = true;
  source.remesh.psnr = psnr;
  source.remeshRms = 1e-3;
  return source;
}

// libdraco's own round trip of `mesh` at `bits` (Edgebreaker at `speed`, positions only,
// equal positions merged first as Draco's tools do on reading a file), and its bytes.
struct DracoRoundTrip {
  TriMesh mesh;
  size_t bytes = 0;
};
DracoRoundTrip dracoRoundTrip(const TriMesh& mesh, int bits, int speed) {
  draco::Mesh d;
  d.set_num_points(uint32_t(mesh.positions.size()));
  draco::GeometryAttribute attribute;
  attribute.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
  const int id = d.AddAttribute(attribute, true, uint32_t(mesh.positions.size()));
  for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
    const float xyz[3] = {float(mesh.positions[v].x()), float(mesh.positions[v].y()), float(mesh.positions[v].z())};
    d.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(v), xyz);
  }
  for (const Triangle& t : mesh.triangles)
    d.AddFace({draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])});
  REQUIRE(d.DeduplicateAttributeValues());
  d.DeduplicatePointIds();
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
  encoder.SetSpeedOptions(speed, speed);
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  draco::EncoderBuffer buffer;
  REQUIRE(encoder.EncodeMeshToBuffer(d, &buffer).ok());
  draco::DecoderBuffer in;
  in.Init(buffer.data(), buffer.size());
  auto decoded = draco::Decoder().DecodeMeshFromBuffer(&in);
  REQUIRE(decoded.ok());
  const draco::Mesh& out = *decoded.value();
  const draco::PointAttribute* position = out.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  TriMesh m;
  for (draco::PointIndex p(0); p < out.num_points(); ++p) {
    float xyz[3];
    REQUIRE(position->ConvertValue<float, 3>(position->mapped_index(p), xyz));
    m.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
  }
  for (draco::FaceIndex f(0); f < out.num_faces(); ++f)
    m.triangles.push_back({out.face(f)[0].value(), out.face(f)[1].value(), out.face(f)[2].value()});
  return {m, buffer.size()};
}

// What the encoder keeps: the smaller of speeds 0 and 3 (speed 0 on a tie).
DracoRoundTrip smallerRoundTrip(const TriMesh& mesh, int bits) {
  DracoRoundTrip slow = dracoRoundTrip(mesh, bits, 0), fast = dracoRoundTrip(mesh, bits, 3);
  return fast.bytes < slow.bytes ? fast : slow;
}

// Positions as a sorted set, and faces as sorted triples of positions (each rotated to
// start at its least corner, keeping orientation): equal whatever the vertex and face order.
using Point = std::array<double, 3>;
std::vector<Point> positionSet(const TriMesh& m) {
  std::vector<Point> out;
  for (const Vec3& p : m.positions) out.push_back({p.x(), p.y(), p.z()});
  std::sort(out.begin(), out.end());
  return out;
}
std::vector<std::array<Point, 3>> faceSet(const TriMesh& m) {
  std::vector<std::array<Point, 3>> out;
  for (const Triangle& t : m.triangles) {
    std::array<Point, 3> f;
    for (int k = 0; k < 3; ++k) f[k] = {m.positions[t[k]].x(), m.positions[t[k]].y(), m.positions[t[k]].z()};
    std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    out.push_back(f);
  }
  std::sort(out.begin(), out.end());
  return out;
}

BundleIndex indexOf(const std::vector<uint8_t>& file) {
  auto index = readBundleIndex(file.data(), file.size());
  REQUIRE(index.ok());
  return std::move(index).value();
}

}  // namespace

TEST_CASE("the exact tail decodes as libdraco's own encode and decode of the input", "[exact][codec]") {
  const TriMesh input = roughInput(5);
  EncodeOptions options;
  options.exact = ExactTail::kAlways;
  for (const int bits : {14, 12}) {
    options.exactBits = bits;
    EncodeReport report;
    auto file = encodeBundle(detected(bumpySphere(3)), options, remeshedSource(input, 90), &report);
    REQUIRE(file.ok());
    const BundleIndex index = indexOf(*file);
    REQUIRE(index.exact.kind == ExactKind::kTail);
    CHECK(index.exact.positionBits == bits);
    CHECK(report.exactBytes == index.exactTail()->length);
    CHECK_THAT(report.exact, Catch::StartsWith("exact tail: " + std::to_string(bits) + "-bit Draco of the input, ") &&
                                 Catch::EndsWith(": asked for"));

    DecodeReport decodeReport;
    auto mesh = decodeBundleFile(*file, UINT64_MAX, -1, &decodeReport);
    REQUIRE(mesh.ok());
    CHECK(decodeReport.exact);
    CHECK(decodeReport.bytesUsed == file->size());
    const DracoRoundTrip slow = dracoRoundTrip(input, bits, 0), fast = dracoRoundTrip(input, bits, 3);
    CHECK(report.exactBytes == std::min(slow.bytes, fast.bytes));
    const TriMesh& draco = slow.mesh;
    CHECK(positionSet(fast.mesh) == positionSet(draco));
    CHECK(mesh->positions.size() == input.positions.size());
    CHECK(index.exact.vertices == draco.positions.size());
    CHECK(index.exact.faces == draco.triangles.size());
    CHECK(positionSet(*mesh) == positionSet(draco));
    CHECK(faceSet(*mesh) == faceSet(draco));
    // Within Draco's quantisation step of the input, as the index says.
    CHECK(test::psnr(input, *mesh) == Approx(report.exactPsnr).margin(0.5));
    CHECK(index.exact.rms > 0);
  }
}

TEST_CASE("in front of a tail, the rest of the bundle costs at most its share of it", "[exact][codec]") {
  const TriMesh input = roughInput(5);
  const SemiRegularMesh sr = detected(bumpySphere(3));
  EncodeOptions options;
  options.exact = ExactTail::kAlways;
  EncodeReport report;
  auto file = encodeBundle(sr, options, remeshedSource(input, 90), &report);
  REQUIRE(file.ok());
  const BundleIndex index = indexOf(*file);
  REQUIRE(index.exactTail());
  const uint64_t tail = index.exactTail()->length, before = file->size() - tail;
  CHECK(double(before) <= options.exactPrefixShare * double(tail));
  CHECK(report.streamBytes > 0);  // a preview: base and some stream bytes
  CHECK(report.headerBytes + report.baseBytes + report.streamBytes + tail == file->size());

  // A rate target cuts the part before the tail instead; the tail stays whole. (A finer
  // step than the remesh's fidelity asks for, so that the streams hold more than that.)
  options.targetBytes = 2000;
  options.relativeStep = 1.0 / (1 << 16);
  auto cut = encodeBundle(sr, options, remeshedSource(input, 90), &report);
  REQUIRE(cut.ok());
  const BundleIndex cutIndex = indexOf(*cut);
  REQUIRE(cutIndex.exactTail());
  CHECK(cut->size() - cutIndex.exactTail()->length <= 2000);
  CHECK(cut->size() - cutIndex.exactTail()->length > 1800);
  CHECK(cutIndex.exactTail()->length == tail);
}

TEST_CASE("the tail comes by itself when the remesh misses its target, and not otherwise", "[exact][codec]") {
  const TriMesh input = roughInput(5);
  const SemiRegularMesh sr = detected(bumpySphere(3));
  auto tailOf = [&](const EncodeOptions& options, const EncodeSource& source, EncodeReport* report) {
    auto file = encodeBundle(sr, options, source, report);
    REQUIRE(file.ok());
    return indexOf(*file).exact.kind;
  };
  EncodeReport report;
  EncodeOptions automatic;  // the default
  CHECK(tailOf(automatic, remeshedSource(input, 72.3), &report) == ExactKind::kTail);
  CHECK_THAT(report.exact, Catch::EndsWith("the remesh reaches 72.3 dB, below the 80.0 dB target"));
  CHECK(tailOf(automatic, remeshedSource(input, 85.2), &report) == ExactKind::kAbsent);
  CHECK(report.exact == "exact tail: none: the remesh reaches 85.2 dB, the target is 80.0 dB");
  CHECK(report.exactBytes == 0);
  // The threshold is a named option (the remesher's fidelity target).
  EncodeOptions higher;
  higher.exactBelowPsnr = 90;
  CHECK(tailOf(higher, remeshedSource(input, 85.2), &report) == ExactKind::kTail);
  // A semi-regular input that was not remeshed never needs one by itself ...
  EncodeSource plain;
  plain.reference = &input;
  CHECK(tailOf(automatic, plain, &report) == ExactKind::kAbsent);
  CHECK(report.exact == "exact tail: none: the input is semi-regular, not remeshed");
  // ... and --no-exact turns the automatic tail off.
  EncodeOptions never;
  never.exact = ExactTail::kNever;
  CHECK(tailOf(never, remeshedSource(input, 72.3), &report) == ExactKind::kAbsent);
  CHECK(report.exact == "exact tail: none: turned off");
}

TEST_CASE("without a tail the bundle is what it was: same streams, no index byte more", "[exact][codec]") {
  const TriMesh input = roughInput(3);
  const SemiRegularMesh sr = detected(bumpySphere(3));
  EncodeOptions never;
  never.exact = ExactTail::kNever;
  auto none = encodeBundle(sr, never, remeshedSource(input, 85));
  auto automatic = encodeBundle(sr, {}, remeshedSource(input, 85));
  REQUIRE(none.ok());
  REQUIRE(automatic.ok());
  CHECK(*none == *automatic);
}

TEST_CASE("a small mesh is exact-only: its base is the exact mesh, with 0 levels", "[exact][codec]") {
  const TriMesh input = roughInput(2);  // 162 vertices: the base alone outweighs 5% of the tail
  EncodeReport report;
  auto file = encodeBundle(detected(bumpySphere(2)), {}, remeshedSource(input, 60), &report);
  REQUIRE(file.ok());
  const BundleIndex index = indexOf(*file);
  CHECK(index.exact.kind == ExactKind::kBase);
  CHECK(index.exact.positionBits == 14);
  CHECK(index.levels == 0);
  CHECK(index.patches.size() == 1);
  CHECK(index.seams.empty());
  CHECK_FALSE(index.hasRemesh);
  CHECK(index.inputVertices == input.positions.size());
  CHECK(report.exactOnly);
  CHECK_THAT(report.exact, Catch::StartsWith("exact only: 14-bit Draco of the input as the base, ") &&
                               Catch::Contains("the remesh reaches 60.0 dB, below the 80.0 dB target, and the "
                                               "header, index and base"));
  // Draco alone, and the few bytes of header and index.
  CHECK(file->size() == report.exactBytes + report.headerBytes + 8);
  CHECK(report.headerBytes < 200);

  // Every decoder's ordinary path gives the exact mesh.
  DecodeReport decodeReport;
  auto mesh = decodeBundleFile(*file, UINT64_MAX, -1, &decodeReport);
  REQUIRE(mesh.ok());
  CHECK(decodeReport.exact);
  const TriMesh draco = smallerRoundTrip(input, 14).mesh;
  CHECK(mesh->positions == draco.positions);
  CHECK(mesh->triangles == draco.triangles);
  auto opened = openBundleFile(file->data(), file->size());
  REQUIRE(opened.ok());
  auto base = decodeBaseChunk(file->data() + index.chunks[0].offset, size_t(index.chunks[0].length));
  REQUIRE(base.ok());
  REQUIRE(opened->decoder.setBaseMesh(*base).ok());
  REQUIRE(feedBundleFile(&opened->decoder, file->data(), file->size()).ok());
  auto again = opened->decoder.mesh();
  REQUIRE(again.ok());
  CHECK(again->positions == draco.positions);
}

TEST_CASE("encodeExactBundle takes what the remesher cannot: a non-manifold vertex", "[exact][codec]") {
  // Two tetrahedra sharing one vertex: Draco splits it, and the decoders take the result.
  TriMesh bow;
  bow.positions = {Vec3(0, 0, 0),  Vec3(1, 0, 0),  Vec3(0, 1, 0), Vec3(0, 0, 1),
                   Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1)};
  bow.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 5, 4}, {0, 4, 6}, {0, 6, 5}, {4, 5, 6}};
  EncodeReport report;
  auto file = encodeExactBundle(bow, {}, {}, "the remesh failed", &report);
  REQUIRE(file.ok());
  CHECK_THAT(report.exact, Catch::EndsWith(": the remesh failed"));
  DecodeReport decodeReport;
  auto mesh = decodeBundleFile(*file, UINT64_MAX, -1, &decodeReport);
  REQUIRE(mesh.ok());
  CHECK(decodeReport.exact);
  CHECK(mesh->positions.size() == 8);
  CHECK(mesh->triangles.size() == 8);
  CHECK(faceSet(*mesh) == faceSet(smallerRoundTrip(bow, 14).mesh));
}

TEST_CASE("the exact mesh codes a triangle soup's surface: copies of a position are one vertex", "[exact][codec]") {
  // Every face with vertices of its own, as STL files and exporters that split normals
  // give them: the tail merges the copies, as Draco's tools do on reading such a file.
  const TriMesh shared = roughInput(3);
  TriMesh soup;
  for (const Triangle& t : shared.triangles) {
    const uint32_t first = uint32_t(soup.positions.size());
    for (int k = 0; k < 3; ++k) soup.positions.push_back(shared.positions[t[k]]);
    soup.triangles.push_back({first, first + 1, first + 2});
  }
  EncodeReport soupReport, sharedReport;
  auto soupFile = encodeExactBundle(soup, {}, {}, "soup", &soupReport);
  auto sharedFile = encodeExactBundle(shared, {}, {}, "shared", &sharedReport);
  REQUIRE(soupFile.ok());
  REQUIRE(sharedFile.ok());
  const BundleIndex index = indexOf(*soupFile);
  CHECK(index.exact.vertices == shared.positions.size());
  CHECK(index.exact.faces == shared.triangles.size());
  CHECK(soupReport.exactBytes == sharedReport.exactBytes);
  auto unmerged = encodeDracoMesh(soup, {14, 0, false, false}, "soup");
  REQUIRE(unmerged.ok());
  CHECK(soupReport.exactBytes * 2 < unmerged->size());
  auto mesh = decodeBundleFile(*soupFile, UINT64_MAX, -1);
  REQUIRE(mesh.ok());
  CHECK(faceSet(*mesh) == faceSet(smallerRoundTrip(shared, 14).mesh));
}

TEST_CASE("decoders take the tail once it is whole, and the streams' surface before", "[exact][codec]") {
  const TriMesh input = roughInput(5);
  EncodeOptions options;
  options.exact = ExactTail::kAlways;
  auto file = encodeBundle(detected(bumpySphere(3)), options, remeshedSource(input, 70));
  REQUIRE(file.ok());
  const BundleIndex index = indexOf(*file);
  REQUIRE(index.exactTail());
  const ChunkRecord tail = *index.exactTail();
  auto progressive = decodeBundleFile(*file, UINT64_MAX, -1, nullptr, ExactUse::kNever);
  REQUIRE(progressive.ok());
  CHECK(progressive->triangles.size() == 20u << (2 * 3));

  // A prefix short of the tail's end is the streams' surface, all of them whole.
  DecodeReport report;
  auto prefix = decodeBundleFile(*file, file->size() - 1, -1, &report);
  REQUIRE(prefix.ok());
  CHECK_FALSE(report.exact);
  CHECK(report.bytesUsed == tail.offset);
  CHECK(prefix->positions == progressive->positions);
  // A depth is a level of the streams' surface.
  auto coarse = decodeBundleFile(*file, UINT64_MAX, 2, &report);
  REQUIRE(coarse.ok());
  CHECK(coarse->triangles.size() == 20u << (2 * 2));

  // Selective decoding: the tail is the last thing a budget buys, never for a region.
  SelectiveDecode all;
  all.bytes = file->size();
  auto exact = decodeBundleSelective(*file, all, &report);
  REQUIRE(exact.ok());
  CHECK(report.exact);
  CHECK(exact->mesh.triangles.size() == input.triangles.size());
  CHECK(exact->facePatch.empty());
  SelectiveDecode shortOfIt = all;
  shortOfIt.bytes = file->size() - 1;
  DecodeReport shortReport;
  auto streams = decodeBundleSelective(*file, shortOfIt, &shortReport);
  REQUIRE(streams.ok());
  CHECK_FALSE(shortReport.exact);
  CHECK(streams->mesh.positions == progressive->positions);
  SelectiveDecode roi = all;
  roi.roi = {0};
  DecodeReport roiReport;
  auto region = decodeBundleSelective(*file, roi, &roiReport);
  REQUIRE(region.ok());
  CHECK_FALSE(roiReport.exact);
  SelectiveDecode asked = all;
  asked.exact = ExactUse::kNever;
  auto noTail = decodeBundleSelective(*file, asked);
  REQUIRE(noTail.ok());
  CHECK(noTail->mesh.positions == progressive->positions);
}

TEST_CASE("faults: truncations and bit flips of a bundle with a tail cost only the tail", "[exact][codec][faults]") {
  const TriMesh input = roughInput(4);
  EncodeOptions options;
  options.exact = ExactTail::kAlways;
  options.targetBytes = 1200;  // a progressive part in front of this small tail
  auto file = encodeBundle(detected(bumpySphere(3)), options, remeshedSource(input, 70));
  REQUIRE(file.ok());
  const BundleIndex index = indexOf(*file);
  REQUIRE(index.exactTail());
  const ChunkRecord tail = *index.exactTail();
  const uint64_t streamStart = index.chunks[1].offset;
  auto progressive = decodeBundleFile(*file, UINT64_MAX, -1, nullptr, ExactUse::kNever);
  REQUIRE(progressive.ok());

  // Every prefix: an error before the base is whole, then the streams' surface as far as
  // the bytes go, and the exact mesh only with the tail's last byte.
  std::vector<size_t> sizes;
  for (size_t n = 0; n < tail.offset; ++n) sizes.push_back(n);
  for (size_t n = tail.offset; n < file->size(); n += 97) sizes.push_back(n);
  sizes.push_back(file->size() - 1);
  sizes.push_back(file->size());
  for (const size_t n : sizes) {
    std::vector<uint8_t> cut(file->begin(), file->begin() + n);
    DecodeReport report;
    auto mesh = decodeBundleFile(cut, UINT64_MAX, -1, &report);
    INFO("prefix of " << n << " bytes");
    if (n < streamStart) {
      CHECK_FALSE(mesh.ok());
      continue;
    }
    REQUIRE(mesh.ok());
    CHECK(report.exact == (n == file->size()));
    if (n >= tail.offset && n < file->size()) CHECK(mesh->positions == progressive->positions);
  }

  // Bit flips in the tail: the streams' surface, bit-identical, and a note naming the tail.
  for (uint64_t at = tail.offset; at < tail.offset + tail.length; at += 13) {
    std::vector<uint8_t> flipped = *file;
    flipped[at] ^= uint8_t(1u << (at % 8));
    DecodeReport report;
    auto mesh = decodeBundleFile(flipped, UINT64_MAX, -1, &report);
    REQUIRE(mesh.ok());
    CHECK_FALSE(report.exact);
    CHECK(report.damagedStreams.empty());
    REQUIRE(report.notes.size() == 1);
    CHECK_THAT(report.notes[0], Catch::Contains("exact tail (chunk " + std::to_string(index.chunks.size() - 1) +
                                                ") dropped: exact tail: CRC mismatch"));
    CHECK(mesh->positions == progressive->positions);
  }
  // A tail whose CRC holds but that Draco refuses: dropped the same way.
  std::vector<uint8_t> forged = *file;
  std::fill(forged.begin() + int64_t(tail.offset), forged.end(), uint8_t(0x5a));
  BundleIndex forgedIndex = index;
  forgedIndex.chunks.back().crc32 = crc32(forged.data() + tail.offset, size_t(tail.length));
  const std::vector<uint8_t> head = writeBundleHeaderAndIndex(forgedIndex);
  std::copy(head.begin(), head.end(), forged.begin());
  DecodeReport report;
  auto mesh = decodeBundleFile(forged, UINT64_MAX, -1, &report);
  REQUIRE(mesh.ok());
  CHECK_FALSE(report.exact);
  REQUIRE(report.notes.size() == 1);
  CHECK_THAT(report.notes[0], Catch::Contains("exact tail: Draco"));
  CHECK(mesh->positions == progressive->positions);
}

TEST_CASE("a version 5 bundle is refused by name", "[exact][codec][faults]") {
  auto file = encodeBundle(detected(bumpySphere(2)), {});
  REQUIRE(file.ok());
  std::vector<uint8_t> older = *file;
  older[4] = 5;
  const uint32_t headerCrc = crc32(older.data(), kBundleHeaderSize - 4);
  std::memcpy(older.data() + 28, &headerCrc, 4);
  auto mesh = decodeBundleFile(older);
  REQUIRE_FALSE(mesh.ok());
  CHECK(mesh.status().message() ==
        "bundle version 5.x: this decoder reads version 6 only (re-encode the mesh with this Patchwave)");
}
