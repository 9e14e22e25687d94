#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "coding/range_coder.h"
#include "core/crc32.h"
#include "patchwave/bundle.h"

using namespace patchwave;

namespace {

// Index bytes of the fixed mesh description; the partition counts follow it.
constexpr size_t kDescription = 100;
constexpr size_t kCountsAt = kBundleHeaderSize + kDescription;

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
  StreamRecord patch;
  patch.chunk = 1;
  patch.filter = 1;
  patch.normalShift = 2;
  patch.flags = kStreamComplete;
  patch.step = 0.001;
  patch.boxMin = {-1, -2, -3};
  patch.boxMax = {0.5f, 0.25f, 3};
  patch.coneAxis = {0, 0, 1};
  patch.coneCos = 0.5f;
  patch.truncation = {{4, storedRmsError(0.5)}, {100, storedRmsError(0.05)}, {5000, storedRmsError(0.001)}};
  StreamRecord second = patch;
  second.chunk = 2;
  second.cluster = 1;
  second.step = 0.002;        // its own step
  second.truncation.clear();  // a doubling table: stored as its errors alone
  for (const uint32_t b : doublingTruncationBytes(300)) second.truncation.push_back({b, storedRmsError(3.0 / b)});
  StreamRecord seam = patch;
  seam.chunk = 3;
  seam.cluster = 255;
  seam.filter = 0;
  seam.normalShift = 3;  // its own normal shift
  seam.patches = {0, 1};
  seam.truncation = {{4, storedRmsError(0.2)}, {200, storedRmsError(0.002)}};
  index.patches = {patch, second};
  index.seams = {seam};
  index.patchOfBaseFace.assign(20, 0);
  for (uint32_t f = 10; f < 20; ++f) index.patchOfBaseFace[f] = 1;
  index.fetchOrder = {{0, 100}, {2, 200}, {1, 300}, {0, 5000}};
  index.extensions = {{0x41424344u, {1, 2, 3}}};
  // Offsets and the file size follow from the lengths: what a reader computes.
  const size_t header = writeBundleHeaderAndIndex(index).size();
  uint64_t at = header;
  for (ChunkRecord& c : index.chunks) {
    c.offset = at;
    at += c.length;
  }
  index.fileSize = at;
  return index;
}

// Offsets and the file size from the chunks' lengths, as a reader computes them.
void placeChunks(BundleIndex* index) {
  uint64_t at = writeBundleHeaderAndIndex(*index).size();
  for (ChunkRecord& c : index->chunks) {
    c.offset = at;
    at += c.length;
  }
  index->fileSize = at;
}

// The sample with an exact tail of `length` bytes after its streams.
BundleIndex sampleWithTail(uint64_t length = 7000) {
  BundleIndex index = sampleIndex();
  index.exact = {ExactKind::kTail, 14, 2500, 4990, 1.5e-5f};
  index.chunks.push_back({ChunkKind::kExactMesh, 0x55555555u, 0, length});
  placeChunks(&index);
  return index;
}

// An exact-only index: its base is the exact mesh, 0 levels, one empty stream.
BundleIndex exactOnlyIndex() {
  BundleIndex index = sampleIndex();
  index.levels = 0;
  index.patches.resize(1);
  index.seams.clear();
  index.fetchOrder.clear();
  index.patchOfBaseFace.assign(index.baseFaces, 0);
  index.patches[0].truncation = {{0, 0}};
  index.chunks = {{ChunkKind::kBase, 0x11111111u, 0, 100}, {ChunkKind::kPatchStream, 0, 0, 0}};
  index.exact = {ExactKind::kBase, 12, 0, 0, 2e-4f};
  placeChunks(&index);
  return index;
}

// Rewrites the header's index size, file size and CRCs after a test edits the index bytes
// (`grown`: bytes the index gained, the file grows as much).
void reseal(std::vector<uint8_t>* bytes, int64_t grown = 0) {
  const uint32_t indexSize = uint32_t(bytes->size() - kBundleHeaderSize);
  std::memcpy(bytes->data() + 12, &indexSize, 4);
  uint64_t fileSize = 0;
  std::memcpy(&fileSize, bytes->data() + 20, 8);
  fileSize = uint64_t(int64_t(fileSize) + grown);
  std::memcpy(bytes->data() + 20, &fileSize, 8);
  const uint32_t indexCrc = crc32(bytes->data() + kBundleHeaderSize, bytes->size() - kBundleHeaderSize);
  std::memcpy(bytes->data() + 16, &indexCrc, 4);
  const uint32_t headerCrc = crc32(bytes->data(), kBundleHeaderSize - 4);
  std::memcpy(bytes->data() + 28, &headerCrc, 4);
}

// Replaces `n` bytes at `at` by `with` and reseals.
std::vector<uint8_t> spliced(std::vector<uint8_t> b, size_t at, size_t n, const std::vector<uint8_t>& with) {
  b.erase(b.begin() + at, b.begin() + at + n);
  b.insert(b.begin() + at, with.begin(), with.end());
  reseal(&b, int64_t(with.size()) - int64_t(n));
  return b;
}

// The first byte where the indexes of `a` and `b` differ: where a field is stored.
size_t fieldAt(const BundleIndex& a, const BundleIndex& b) {
  const std::vector<uint8_t> x = writeBundleHeaderAndIndex(a), y = writeBundleHeaderAndIndex(b);
  size_t i = kBundleHeaderSize;
  while (i < x.size() && i < y.size() && x[i] == y[i]) ++i;
  REQUIRE(i < x.size());
  return i;
}

// The index that `b` holds (it must read).
BundleIndex readBack(const std::vector<uint8_t>& b) {
  auto r = readBundleIndex(b.data(), b.size());
  REQUIRE(r.ok());
  return std::move(r).value();
}

std::string refusal(const std::vector<uint8_t>& b) {
  auto r = readBundleIndex(b.data(), b.size());
  REQUIRE_FALSE(r.ok());
  return r.status().message();
}
std::string refusal(const BundleIndex& index) { return refusal(writeBundleHeaderAndIndex(index)); }

}  // namespace

TEST_CASE("index round trip", "[bundle]") {
  const BundleIndex index = sampleIndex();
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto size = bundleHeaderAndIndexSize(bytes.data(), kBundleHeaderSize);
  REQUIRE(size.ok());
  CHECK(*size == bytes.size());
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  CHECK(back->versionMajor == kBundleVersionMajor);
  CHECK(back->inputVertices == 1234);
  CHECK(back->levels == 4);
  CHECK(back->boxMax[2] == 3.0);
  CHECK(back->remeshRms == 1e-4);
  CHECK(back->fileSize == index.fileSize);
  REQUIRE(back->chunks.size() == 4);
  for (size_t c = 0; c < 4; ++c) {
    INFO("chunk " << c);
    CHECK(int(back->chunks[c].kind) == int(index.chunks[c].kind));
    CHECK(back->chunks[c].crc32 == index.chunks[c].crc32);
    CHECK(back->chunks[c].offset == index.chunks[c].offset);
    CHECK(back->chunks[c].length == index.chunks[c].length);
  }
  REQUIRE(back->patches.size() == 2);
  CHECK(back->patches[0].filter == 1);
  CHECK(back->patches[0].flags == kStreamComplete);
  CHECK(back->patches[0].step == 0.001);
  CHECK(back->patches[1].step == 0.002);
  CHECK(back->patches[0].normalShift == 2);
  CHECK(back->seams[0].normalShift == 3);
  CHECK(back->seams[0].step == 0.001);
  CHECK(back->patches[0].cluster == 255);
  CHECK(back->patches[1].cluster == 1);
  CHECK(back->seams[0].cluster == 255);
  CHECK(back->seams[0].filter == 0);
  REQUIRE(back->patches[0].truncation.size() == 3);
  CHECK(back->patches[0].truncation[1].bytes == 100);
  CHECK(back->patches[0].truncation[1].rmsError == storedRmsError(0.05));
  CHECK(back->patches[0].truncation[2].bytes == 5000);
  REQUIRE(back->patches[1].truncation.size() == 7);  // 4, 16, 32, 64, 128, 256, 300
  for (size_t i = 0; i < 7; ++i) {
    CHECK(back->patches[1].truncation[i].bytes == index.patches[1].truncation[i].bytes);
    CHECK(back->patches[1].truncation[i].rmsError == index.patches[1].truncation[i].rmsError);
  }
  REQUIRE(back->seams.size() == 1);
  CHECK(back->seams[0].patches == std::array<uint32_t, 2>{0, 1});
  CHECK(back->seams[0].truncation[1].bytes == 200);
  for (uint32_t s = 0; s < 3; ++s) CHECK(back->stream(s).chunk == s + 1);
  CHECK(back->patchOfBaseFace == index.patchOfBaseFace);
  REQUIRE(back->fetchOrder.size() == 4);
  CHECK(back->fetchOrder[1].stream == 2);
  CHECK(back->fetchOrder[3].bytes == 5000);
  REQUIRE(back->extensions.size() == 1);
  CHECK(back->extensions[0].tag == 0x41424344u);
  CHECK(back->extensions[0].bytes == std::vector<uint8_t>{1, 2, 3});
  // Written back unchanged: an unknown section survives a rewrite, and rounded fields
  // (boxes, cones, errors) read back are stored as they are.
  CHECK(writeBundleHeaderAndIndex(*back) == bytes);
  // The early base range a client reads from the fixed description.
  uint32_t baseLength = 0, baseCrc = 0;
  std::memcpy(&baseLength, bytes.data() + kBundleHeaderSize + 16, 4);
  std::memcpy(&baseCrc, bytes.data() + kBundleHeaderSize + 20, 4);
  CHECK(baseLength == 100);
  CHECK(baseCrc == 0x11111111u);
}

TEST_CASE("the exact tail's record round-trips; its chunk follows the streams", "[bundle][exact]") {
  const BundleIndex index = sampleWithTail();
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  const auto back = readBack(bytes);
  CHECK(back.exact.kind == ExactKind::kTail);
  CHECK(back.exact.positionBits == 14);
  CHECK(back.exact.vertices == 2500);
  CHECK(back.exact.faces == 4990);
  CHECK(back.exact.rms == 1.5e-5f);
  REQUIRE(back.exactTail() != nullptr);
  const ChunkRecord& tail = *back.exactTail();
  CHECK(tail.kind == ChunkKind::kExactMesh);
  CHECK(tail.crc32 == 0x55555555u);
  CHECK(tail.length == 7000);
  CHECK(tail.offset == back.chunks[3].offset + back.chunks[3].length);  // after the last seam
  CHECK(back.fileSize == tail.offset + tail.length);
  CHECK(back.fetchOrder == sampleIndex().fetchOrder);  // streams only: the tail comes after all
  CHECK(writeBundleHeaderAndIndex(back) == bytes);

  // An index without an exact mesh spends no byte on it; a tail's record takes a few.
  const size_t without = writeBundleHeaderAndIndex(sampleIndex()).size();
  CHECK(bytes.size() > without);
  CHECK(bytes.size() <= without + 20);
  BundleIndex none = index;
  none.exact = {};
  none.chunks.pop_back();
  CHECK(writeBundleHeaderAndIndex(none).size() == without);
}

TEST_CASE("an exact-only index: the base is the exact mesh, with 0 levels and one empty stream", "[bundle][exact]") {
  const BundleIndex index = exactOnlyIndex();
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  const auto back = readBack(bytes);
  CHECK(back.exact.kind == ExactKind::kBase);
  CHECK(back.exact.positionBits == 12);
  CHECK(back.exact.vertices == index.baseVertices);  // the base's counts
  CHECK(back.exact.faces == index.baseFaces);
  CHECK(back.exactTail() == nullptr);
  CHECK(back.levels == 0);
  CHECK(back.chunks.size() == 2);
  CHECK(back.fileSize == fixedBundleBytes(back));
  CHECK(writeBundleHeaderAndIndex(back) == bytes);

  // Anything that refines the base is refused with it.
  BundleIndex bad = exactOnlyIndex();
  bad.levels = 1;
  CHECK_THAT(refusal(bad), Catch::Contains("an exact base with 1 levels"));
  bad = exactOnlyIndex();
  bad.chunks[1].length = 10;
  bad.patches[0].truncation = {{0, 0}, {10, 0}};
  placeChunks(&bad);
  CHECK_THAT(refusal(bad), Catch::Contains("an exact base"));
  bad = sampleIndex();
  bad.exact = {ExactKind::kBase, 12, 0, 0, 0};
  CHECK_THAT(refusal(bad), Catch::Contains("an exact base with 4 levels, 2 patches"));
}

TEST_CASE("exact mesh record fields out of range are refused", "[bundle][exact]") {
  BundleIndex bad = sampleWithTail();
  bad.exact.positionBits = 7;
  CHECK_THAT(refusal(bad), Catch::Contains("exact mesh of 7-bit positions"));
  bad.exact.positionBits = 31;
  CHECK_THAT(refusal(bad), Catch::Contains("exact mesh of 31-bit positions"));
  bad = sampleWithTail();
  bad.exact.rms = std::nanf("");
  CHECK_THAT(refusal(bad), Catch::Contains("exact mesh error is not a distance"));
  bad.exact.rms = -1;
  CHECK_THAT(refusal(bad), Catch::Contains("exact mesh error is not a distance"));
  bad = sampleWithTail(1);
  bad.chunks.back().length = 0;
  placeChunks(&bad);
  CHECK_THAT(refusal(bad), Catch::Contains("empty exact tail"));
  bad = sampleWithTail(10);
  bad.exact.vertices = 100;
  bad.exact.faces = 64 * 10 + 65;  // more than its bytes can hold
  CHECK_THAT(refusal(bad), Catch::Contains("exact mesh faces 705 above 704"));
  bad.exact.faces = 100;
  bad.exact.vertices = 2;
  CHECK_THAT(refusal(bad), Catch::Contains("empty exact mesh"));

  // A tail past the file, or a file longer than its chunks, is refused.
  std::vector<uint8_t> b = writeBundleHeaderAndIndex(sampleWithTail());
  reseal(&b, -1);  // the file one byte shorter than the tail needs
  CHECK_THAT(refusal(b), Catch::Contains("exact tail length past the file"));
  b = writeBundleHeaderAndIndex(sampleWithTail());
  reseal(&b, 1);
  CHECK_THAT(refusal(b), Catch::Contains("the chunks end at byte"));
}

TEST_CASE("the sample index costs few bytes a stream", "[bundle]") {
  BundleIndex index = sampleIndex();
  index.extensions.clear();
  index.fetchOrder.clear();
  // 100 bytes of mesh description, 2 counts, 3 bytes of ids and seam pairs; then per
  // stream flags, CRC, length, box, cone, table (a step and a shift where they differ).
  const size_t bytes = writeBundleHeaderAndIndex(index).size() - kBundleHeaderSize;
  CHECK(bytes <= kDescription + 2 + 3 + 3 * 26 + 8 + 1 + 2);
}

TEST_CASE("boxes are stored outward, cones widened: both still hold what they held", "[bundle]") {
  BundleIndex index = sampleIndex();
  uint32_t seed = 7;
  auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return double(seed >> 8) / double(1u << 24);
  };
  for (int trial = 0; trial < 200; ++trial) {
    StreamRecord& p = index.patches[0];
    for (int a = 0; a < 3; ++a) {
      const double lo = index.boxMin[a], span = index.boxMax[a] - lo;
      double u = next(), v = next();
      if (u > v) std::swap(u, v);
      p.boxMin[a] = float(lo + span * u);
      p.boxMax[a] = float(lo + span * v);
    }
    const double z = 2 * next() - 1, phi = 6.283185307179586 * next(), r = std::sqrt(1 - z * z);
    p.coneAxis = {float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)};
    p.coneCos = float(2 * next() - 1);
    const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
    auto back = readBundleIndex(bytes.data(), bytes.size());
    REQUIRE(back.ok());
    const StreamRecord& q = back->patches[0];
    for (int a = 0; a < 3; ++a) {
      CHECK(q.boxMin[a] <= p.boxMin[a]);
      CHECK(q.boxMax[a] >= p.boxMax[a]);
      // At most one 255th of the mesh box (and a float step) wider a side.
      const double step = (index.boxMax[a] - index.boxMin[a]) / 255 + 1e-6;
      CHECK(p.boxMin[a] - q.boxMin[a] <= step);
      CHECK(q.boxMax[a] - p.boxMax[a] <= step);
    }
    // Every direction within the given cone lies within the stored one: the stored
    // half-angle covers the given one plus the angle between the two axes.
    const double given = std::acos(double(p.coneCos));
    const double dot = double(p.coneAxis[0]) * q.coneAxis[0] + double(p.coneAxis[1]) * q.coneAxis[1] +
                       double(p.coneAxis[2]) * q.coneAxis[2];
    const double between = std::acos(std::min(1.0, dot));
    const double stored = std::acos(double(q.coneCos));
    // Less a slack of 1/100 of a code (the encoder's cones are wider than that).
    CHECK(stored >= std::min(given + between, 3.14159265358979) - 1.3e-4);
    CHECK(stored <= given + between + 3.14159265358979 / 255 + 0.02);  // a code and the axis's rounding
    CHECK(writeBundleHeaderAndIndex(*back) == bytes);
  }
  // A cone of every direction stays one.
  index.patches[0].coneCos = -1;
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  CHECK(back->patches[0].coneCos == -1.0f);
}

TEST_CASE("errors are stored to 6 significant bits, non-increasing along a table", "[bundle]") {
  CHECK(storedRmsError(0) == 0);
  CHECK(storedRmsError(-1) == 0);
  CHECK(storedRmsError(std::nan("")) == 0);
  CHECK(storedRmsError(1) == 1);
  CHECK(storedRmsError(0.75) == 0.75f);
  for (double v = 1e-15; v < 1e15; v *= 1.37) {
    const double s = storedRmsError(v);
    CHECK(std::abs(s - v) <= v / 64 * 1.0001);
    CHECK(storedRmsError(s) == float(s));  // stored values are kept as they are
  }
  CHECK(storedRmsError(1e30) == storedRmsError(1e25));  // clamped at the top code
  BundleIndex index = sampleIndex();
  index.fetchOrder.clear();
  index.patches[0].truncation = {{4, 0.01f}, {100, 0.5f}, {5000, 0.02f}};
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  const auto& t = back->patches[0].truncation;
  CHECK(t[0].rmsError == storedRmsError(0.01));
  CHECK(t[1].rmsError == t[0].rmsError);
  CHECK(t[2].rmsError == t[0].rmsError);
}

TEST_CASE("bounds are stored rounded up in quarter octaves above the error, 0 at the last point", "[bundle]") {
  BundleIndex index = sampleIndex();
  index.fetchOrder.clear();
  auto& t = index.patches[0].truncation;
  t = {{0, 0.01f, 0.3f}, {100, 0.005f, 0.31f}, {1000, 0.001f, 0.0002f}, {5000, 0.0005f, 0.7f}};
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  const auto& r = back->patches[0].truncation;
  REQUIRE(r.size() == t.size());
  for (size_t i = 0; i + 1 < r.size(); ++i) {
    CHECK(r[i].maxError >= t[i].maxError);                                  // never below the bound given
    CHECK(r[i].maxError >= r[i].rmsError);                                  // nor below the point's error
    CHECK(r[i].maxError <= std::max(t[i].maxError, r[i].rmsError) * 1.2f);  // within a quarter octave
  }
  CHECK(r[2].maxError == r[2].rmsError);  // a bound below the error is stored as the error
  CHECK(r.back().maxError == 0);          // the whole stream lacks nothing
  // What a reader got is written back unchanged.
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

TEST_CASE("without stored steps the order is derived from the stored tables", "[bundle]") {
  BundleIndex index = sampleIndex();
  index.fetchOrder.clear();
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  CHECK(back->fetchOrder == derivedFetchOrder(*back));
  CHECK_FALSE(back->fetchOrder.empty());
  // An order equal to the derived one is not stored: the index is as small as without.
  BundleIndex same = *back;
  CHECK(writeBundleHeaderAndIndex(same) == bytes);
}

TEST_CASE("damaged headers and indexes are refused with a reason", "[bundle]") {
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(sampleIndex());
  std::vector<uint8_t> b = good;
  b[0] = 'X';
  CHECK_THAT(refusal(b), Catch::Contains("magic"));

  b = good;
  b[40] ^= 0xff;  // inside the index
  CHECK_THAT(refusal(b), Catch::Contains("CRC"));

  b = good;
  b[9] ^= 1;  // flags, covered by the header CRC
  CHECK_THAT(refusal(b), Catch::Contains("header: CRC"));

  // Versions 2 to 5 are older layouts (5: truncation points without their bounds):
  // refused, with what to do.
  for (const uint8_t older : {2, 3, 4, 5}) {
    b = good;
    b[4] = older;
    reseal(&b);
    CHECK_THAT(refusal(b),
               Catch::Contains("bundle version " + std::to_string(older) + ".x") && Catch::Contains("re-encode"));
  }
  b[4] = 5;
  reseal(&b);
  CHECK(refusal(b) == "bundle version 5.x: this decoder reads version 6 only (re-encode the mesh with this Patchwave)");
  b[4] = 7;
  reseal(&b);
  CHECK(refusal(b) == "bundle version 7.x: this decoder reads version 6 only");

  b.assign(good.begin(), good.begin() + 20);
  CHECK_THAT(refusal(b), Catch::Contains("needs 32"));

  b.assign(good.begin(), good.end() - 5);
  CHECK_THAT(refusal(b), Catch::Contains("header and index need"));

  // An index that claims to be a gigabyte is refused from the header alone.
  b = good;
  const uint32_t huge = 1u << 30;
  std::memcpy(b.data() + 12, &huge, 4);
  const uint32_t headerCrc = crc32(b.data(), kBundleHeaderSize - 4);
  std::memcpy(b.data() + 28, &headerCrc, 4);
  auto size = bundleHeaderAndIndexSize(b.data(), b.size());
  REQUIRE_FALSE(size.ok());
  CHECK_THAT(size.status().message(), Catch::Contains("index of"));
}

TEST_CASE("mesh description fields are checked", "[bundle]") {
  BundleIndex bad = sampleIndex();
  bad.levels = 40;
  CHECK_THAT(refusal(bad), Catch::Contains("levels"));

  bad = sampleIndex();
  bad.patches[0].step = -1;  // stream 0's step is the bundle's
  CHECK_THAT(refusal(bad), Catch::Contains("step is not positive"));

  bad = sampleIndex();
  bad.patches[0].normalShift = 17;
  CHECK_THAT(refusal(bad), Catch::Contains("normal shift 17"));

  bad = sampleIndex();
  bad.baseFaces = kMaxBaseFaces + 1;
  CHECK_THAT(refusal(bad), Catch::Contains("base faces (at most"));

  bad = sampleIndex();
  bad.boxMin[1] = 5;  // above its max
  CHECK_THAT(refusal(bad), Catch::Contains("bounding box is not a box"));
  bad.boxMin[1] = std::nan("");
  CHECK_THAT(refusal(bad), Catch::Contains("bounding box is not a box"));
  bad.boxMin[1] = -1e308;  // its extent overflows: no 255ths of it
  bad.boxMax[1] = 1e308;
  CHECK_THAT(refusal(bad), Catch::Contains("bounding box is not a box"));

  std::vector<uint8_t> b = writeBundleHeaderAndIndex(sampleIndex());
  b[kBundleHeaderSize + 27] = 1;  // reserved
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("reserved"));
  b = writeBundleHeaderAndIndex(sampleIndex());
  b[kBundleHeaderSize + 26] = 3;  // exact mesh kind
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("unknown exact mesh kind 3"));
}

TEST_CASE("varints: truncated, overlong and out of range ones are refused", "[bundle]") {
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(sampleIndex());
  REQUIRE(good[kCountsAt] == 2);  // patch count

  // Overlong: 2 as 0x82 0x00. Every value has one encoding.
  CHECK_THAT(refusal(spliced(good, kCountsAt, 1, {0x82, 0x00})), Catch::Contains("overlong varint (patch count)"));
  // Above what the index could hold.
  CHECK_THAT(refusal(spliced(good, kCountsAt, 1, {0xff, 0xff, 0x03})), Catch::Contains("patch count 65535 above"));
  // Past 2^64, and runs of continuation bytes.
  std::vector<uint8_t> run(10, 0x80);
  run.push_back(0x01);
  CHECK_THAT(refusal(spliced(good, kCountsAt, 1, run)), Catch::Contains("varint above 2^64"));
  // The index's last varint (the extension count) cut in two: a truncated varint.
  BundleIndex plain = sampleIndex();
  plain.extensions.clear();
  std::vector<uint8_t> b = writeBundleHeaderAndIndex(plain);
  REQUIRE(b.back() == 0);  // no sections
  CHECK_THAT(refusal(spliced(b, b.size() - 1, 1, {0x80})),
             Catch::Contains("truncated varint (extension section count)"));
  // Zero patches.
  CHECK_THAT(refusal(spliced(good, kCountsAt, 1, {0x00})), Catch::Contains("0 patches"));
  // More seams than the index holds.
  CHECK_THAT(refusal(spliced(good, kCountsAt + 1, 1, {0xff, 0x7f})), Catch::Contains("seam count"));
}

TEST_CASE("chunk lengths: past the file, or not ending with it, are refused", "[bundle]") {
  const BundleIndex index = sampleIndex();
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(index);
  // The base chunk past the file.
  std::vector<uint8_t> b = good;
  const uint32_t farBase = 1u << 30;
  std::memcpy(b.data() + kBundleHeaderSize + 16, &farBase, 4);
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("base chunk of 1073741824 bytes past the file"));

  // A stream longer than what is left of the file: its length varint (5000 = 0x88 0x27).
  BundleIndex longer = index;
  longer.chunks[1].length = 5001;
  const size_t lengthAt = fieldAt(index, longer);
  REQUIRE(good[lengthAt] == 0x88);
  REQUIRE(good[lengthAt + 1] == 0x27);
  CHECK_THAT(refusal(spliced(good, lengthAt, 2, {0xff, 0xff, 0x7f})), Catch::Contains("stream length past the file"));
  // Shorter: the chunks end before the file does.
  b = good;
  b[lengthAt] = 0x87;
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("the chunks end at byte"));
  // A file size that is not where the chunks end.
  b = good;
  reseal(&b, 1);
  CHECK_THAT(refusal(b), Catch::Contains("the chunks end at byte"));
}

TEST_CASE("stream record fields out of range are refused", "[bundle]") {
  const BundleIndex index = sampleIndex();
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(index);
  // Flags: stream 0's first byte (it differs with the filter).
  BundleIndex other = index;
  other.patches[0].filter = 0;
  const size_t flagsAt = fieldAt(index, other);
  std::vector<uint8_t> b = good;
  b[flagsAt] |= 0x80;
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("patch 0: unknown flags"));
  b = good;
  b[flagsAt] = uint8_t((b[flagsAt] & ~3) | 2);
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("patch 0: cluster code 2"));

  // A stream's own step must be positive too.
  BundleIndex bad = index;
  bad.patches[1].step = 0;
  CHECK_THAT(refusal(bad), Catch::Contains("patch 1: quantisation step is not positive"));
  bad = index;
  bad.seams[0].normalShift = 20;
  CHECK_THAT(refusal(bad), Catch::Contains("seam 0: normal shift 20"));

  // Box codes: a low code above the high one.
  other = index;
  other.patches[0].boxMin[0] = 0;
  const size_t boxAt = fieldAt(index, other);
  b = good;
  b[boxAt] = 255;
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("patch 0: box codes 255 >"));

  // Truncation points out of order (an increment of 0), past the stream, none at all.
  bad = index;
  bad.patches[0].truncation = {{100, 0.1f}, {10, 0.05f}, {5000, 0.01f}};
  CHECK_THAT(refusal(bad), Catch::Contains("out of order"));
  bad = index;
  bad.patches[1].truncation = {{301, 0.1f}, {300, 0.01f}};
  CHECK_THAT(refusal(bad), Catch::Contains("past its stream"));
  bad = index;
  bad.patches[0].truncation = {{4, 0.1f}, {5000, 0.05f}, {5000, 0.01f}};  // the last is the stream's end
  CHECK_THAT(refusal(bad), Catch::Contains("past its stream"));
  other = index;
  other.seams[0].truncation[0].bytes = 5;
  const size_t seamPointsAt = fieldAt(index, other) - 1;  // the count before the first increment
  REQUIRE(good[seamPointsAt] == 2);
  b = good;
  b[seamPointsAt] = 0;
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("seam 0: 0 truncation points"));
  b[seamPointsAt] = 100;  // more than the bytes left
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("seam 0: 100 truncation points"));
}

// The stream fields block as the index codes it (index_writer.cpp), from values that may be
// invalid: per stream its header (format 0x21, bit-plane changes as given), then (seam or
// not) point 0's change as given and its decrements.
struct StreamValues {
  bool seam;
  std::vector<int64_t> errors;             // point 0's change, then decrements
  std::array<int64_t, 3> planes{0, 0, 0};  // changes from the stream before's
  std::vector<int64_t> bounds;             // steps: point 0's change, then changes (all points but the last)
};
std::vector<uint8_t> codedFields(const std::vector<StreamValues>& streams) {
  RangeEncoder rc;
  BitModel sameFormat, planes[3][24], models[2][2][24];  // [first, drop][patch, seam][position]
  BitModel bounds[2][24];                                // [first, change][position]
  auto put = [&](BitModel* m, uint64_t v) {
    const uint64_t x = v + 1;
    int n = 0;
    while ((x >> (n + 1)) != 0) ++n;
    for (int j = 0; j < n; ++j) rc.encode(m[std::min(j, 23)], 1);
    rc.encode(m[std::min(n, 23)], 0);
    for (int j = n - 1; j >= 0; --j) rc.encodeBypass(int((x >> j) & 1));
  };
  auto zigzag = [](int64_t d) { return uint64_t(d >= 0 ? 2 * d : -2 * d - 1); };
  for (size_t s = 0; s < streams.size(); ++s) {
    if (s == 0)
      for (int k = 0; k < 8; ++k) rc.encodeBypass((0x21 >> k) & 1);
    else
      rc.encode(sameFormat, 1);
    for (int c = 0; c < 3; ++c) put(planes[c], zigzag(streams[s].planes[c]));
    const auto& values = streams[s].errors;
    put(models[0][streams[s].seam], zigzag(values[0]));
    for (size_t i = 1; i < values.size(); ++i) put(models[1][streams[s].seam], uint64_t(values[i]));
    for (size_t i = 0; i < streams[s].bounds.size(); ++i) put(bounds[i > 0], zigzag(streams[s].bounds[i]));
  }
  rc.finish();
  std::vector<uint8_t> out = rc.takeBytes();
  out.insert(out.begin(), uint8_t(out.size()));  // its varint length (< 128 here)
  return out;
}

// The sample's stream headers: format 0x21 (zerotree version 1, primed contexts), bit-planes.
BundleIndex withHeaders(BundleIndex index) {
  index.patches[0].streamHeader = {0x21, 12, 10, 11};
  index.patches[1].streamHeader = {0x21, 13, 10, 9};
  index.seams[0].streamHeader = {0x21, 9, 8, 8};
  return index;
}

// The sample's streams' values (plane changes; codes of its tables: changes, then decrements).
std::vector<StreamValues> sampleValues(const BundleIndex& index) {
  std::vector<StreamValues> out;
  int64_t first[2] = {0, 0};
  auto code = [](float rms) -> int64_t {  // the code of a stored value (FORMAT.md)
    if (rms == 0) return 0;
    for (int64_t c = 1; c <= 4096; ++c)
      if (std::ldexp(float(32 + (c - 1) % 32), int((c - 1) / 32) - 69) == rms) return c;
    return -1;
  };
  for (uint32_t s = 0; s < index.streamCount(); ++s) {
    const bool seam = s >= index.patches.size();
    const auto& t = index.stream(s).truncation;
    std::vector<int64_t> v;
    int64_t c = code(t[0].rmsError);
    v.push_back(c - first[seam]);
    first[seam] = c;
    for (size_t i = 1; i < t.size(); ++i) {
      const int64_t next = code(t[i].rmsError);
      v.push_back(c - next);
      c = next;
    }
    StreamValues values{seam, v, {0, 0, 0}, {}};
    values.bounds.assign(t.size() - 1, 0);  // the sample's bounds are its errors
    for (int k = 0; k < 3; ++k)
      values.planes[k] =
          int64_t(index.stream(s).streamHeader[1 + k]) - (s ? index.stream(s - 1).streamHeader[1 + k] : 0);
    out.push_back(values);
  }
  return out;
}

TEST_CASE("stream fields: headers round-trip; codes out of range and corrupt codes are refused", "[bundle]") {
  const BundleIndex index = withHeaders(sampleIndex());
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(good.data(), good.size());
  REQUIRE(back.ok());
  for (uint32_t s = 0; s < 3; ++s) CHECK(back->stream(s).streamHeader == index.stream(s).streamHeader);
  const auto values = sampleValues(index);
  const std::vector<uint8_t> same = codedFields(values);
  const auto found = std::search(good.begin() + kCountsAt, good.end(), same.begin(), same.end());
  REQUIRE(found != good.end());  // the helper codes as the index does
  const size_t at = size_t(found - good.begin());
  auto with = [&](const std::vector<StreamValues>& v) { return spliced(good, at, same.size(), codedFields(v)); };
  CHECK(readBundleIndex(with(values).data(), with(values).size()).ok());
  // The seam's first code above the top code, and below 0.
  auto v = values;
  v[2].errors[0] = 5000;
  CHECK_THAT(refusal(with(v)), Catch::Contains("seam 0: error code") && Catch::Contains("outside 0..4096"));
  v = values;
  v[0].errors[0] = -1;
  CHECK_THAT(refusal(with(v)), Catch::Contains("patch 0: error code -1"));
  // A decrement past 0.
  v = values;
  v[1].errors[3] = 5000;
  CHECK_THAT(refusal(with(v)), Catch::Contains("patch 1: error decrement 5000 above the code"));
  // An Exp-Golomb code of more than 16 bits.
  v = values;
  v[0].errors[1] = int64_t(1) << 20;
  CHECK_THAT(refusal(with(v)), Catch::Contains("patch 0: corrupt code"));
  // Bit-planes below 0 and above a byte.
  v = values;
  v[1].planes[2] = -12;  // from the patch before's 11
  CHECK_THAT(refusal(with(v)), Catch::Contains("patch 1: bit-planes -1 outside 0..255"));
  v = values;
  v[2].planes[0] = 300;
  CHECK_THAT(refusal(with(v)), Catch::Contains("seam 0: bit-planes 313 outside 0..255"));
  // A bound below its error's code, and one past the top code.
  v = values;
  v[0].bounds[0] = -1;
  CHECK_THAT(refusal(with(v)), Catch::Contains("patch 0: bound of -1 steps"));
  v = values;
  v[1].bounds[1] = 600;
  CHECK_THAT(refusal(with(v)), Catch::Contains("patch 1: bound of 600 steps") && Catch::Contains("past 4096"));
  // A block longer than what is left of the index.
  std::vector<uint8_t> b = good;
  b[at] = 0x7f;
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("stream fields of 127 bytes"));
}

TEST_CASE("truncation errors of many streams cost well under a byte a point", "[bundle]") {
  // 40 streams of 5000 bytes (doubling tables of 11 points) whose errors start close
  // together and fall by 15 to 30 codes a doubling, as the encoder's do.
  BundleIndex index = sampleIndex();
  index.chunks.resize(1);
  index.patches.assign(40, sampleIndex().patches[0]);
  index.seams.clear();
  index.fetchOrder.clear();
  for (uint32_t f = 0; f < index.baseFaces; ++f) index.patchOfBaseFace[f] = f % 40;
  uint32_t seed = 7;
  auto rng = [&seed] {  // uniform in [0, 1)
    seed = seed * 1664525u + 1013904223u;
    return double(seed >> 8) / double(1u << 24);
  };
  size_t points = 0;
  for (uint32_t p = 0; p < 40; ++p) {
    index.chunks.push_back({ChunkKind::kPatchStream, p, 0, 5000});
    StreamRecord& r = index.patches[p];
    r.chunk = p + 1;
    r.truncation.clear();
    double rms = 0.01 * (1 + 0.1 * rng());
    for (const uint32_t b : doublingTruncationBytes(5000)) {
      r.truncation.push_back({b, storedRmsError(rms)});
      rms *= std::exp2(-(15 + 15 * rng()) / 32);
    }
    points += r.truncation.size();
  }
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  for (uint32_t p = 0; p < 40; ++p)
    for (size_t i = 0; i < back->patches[p].truncation.size(); ++i)
      CHECK(back->patches[p].truncation[i].rmsError == index.patches[p].truncation[i].rmsError);
  // The same index with every error 0 (codes that cost next to nothing): the difference
  // is what the errors cost.
  BundleIndex zero = index;
  for (StreamRecord& r : zero.patches)
    for (TruncationRecord& t : r.truncation) t.rmsError = 0;
  const double perPointBits = 8.0 * double(bytes.size() - writeBundleHeaderAndIndex(zero).size()) / double(points);
  INFO(perPointBits << " bits a point");
  CHECK(perPointBits <= 6);
}

// A partition coded as the index codes it (index_writer.cpp), from decisions that may be
// invalid: face 0's id, then per further face {change, back, id} (back only counts once
// a change has happened; id only when there is no back), then the seam pairs.
std::vector<uint8_t> codedPartition(int bits, uint32_t first, const std::vector<std::array<uint32_t, 3>>& faces,
                                    const std::vector<std::array<uint32_t, 2>>& seams) {
  RangeEncoder rc;
  BitModel change[2], back;
  auto put = [&](uint32_t v) {
    for (int k = 0; k < bits; ++k) rc.encodeBypass(int((v >> k) & 1u));
  };
  put(first);
  int changed = 0;
  bool before = false;
  for (const auto& [c, b, id] : faces) {
    rc.encode(change[changed], int(c));
    changed = int(c);
    if (!c) continue;
    if (before) rc.encode(back, int(b));
    if (!before || !b) put(id);
    before = true;
  }
  for (const auto& [x, y] : seams) {
    put(x);
    put(y);
  }
  rc.finish();
  std::vector<uint8_t> out = rc.takeBytes();
  out.insert(out.begin(), uint8_t(out.size()));  // its varint length (< 128 here)
  return out;
}

// The sample's partition (20 faces, patch 0 then patch 1 from face 10, seam (0, 1)) with
// face 10's change, and the seam pair, as given.
std::vector<uint8_t> samplePartition(uint32_t changeTo, std::array<uint32_t, 2> seam) {
  std::vector<std::array<uint32_t, 3>> faces(19, {0, 0, 0});
  faces[9] = {1, 0, changeTo};
  return codedPartition(1, 0, faces, {seam});
}

TEST_CASE("the partition: ids and seam pairs are checked", "[bundle]") {
  const BundleIndex index = sampleIndex();
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(index);
  const size_t idsAt = kCountsAt + 2;
  const std::vector<uint8_t> same = samplePartition(1, {0, 1});
  REQUIRE(std::vector<uint8_t>(good.begin() + idsAt, good.begin() + idsAt + same.size()) == same);
  auto with = [&](const std::vector<uint8_t>& partition) { return spliced(good, idsAt, same.size(), partition); };
  CHECK_THAT(refusal(with(samplePartition(1, {1, 1}))), Catch::Contains("seam joins patches 1 and 1 of 2"));
  CHECK_THAT(refusal(with(samplePartition(1, {1, 0}))), Catch::Contains("seam joins patches 1 and 0 of 2"));
  // A change to the patch the faces had already: not the one encoding.
  CHECK_THAT(refusal(with(samplePartition(0, {0, 1}))),
             Catch::Contains("base face 10: a patch change to the same patch 0"));
  // Cut short, it reads zeros: all faces in patch 0 and the seam (0, 0).
  CHECK_THAT(refusal(with({0})), Catch::Contains("seam joins patches 0 and 0 of 2"));
  // A length past the index.
  std::vector<uint8_t> b = good;
  b[idsAt] = 0x7f;
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("partition length"));

  // One patch cannot have a seam.
  BundleIndex one = index;
  one.patches.resize(1);
  one.chunks.erase(one.chunks.begin() + 2);
  one.seams[0].chunk = 2;
  one.patchOfBaseFace.assign(20, 0);
  one.fetchOrder.clear();
  CHECK_THAT(refusal(one), Catch::Contains("one patch with 1 seams"));

  // More base faces than a base chunk of its length can hold.
  BundleIndex many = index;
  many.baseFaces = 64 * 100 + 65;  // the base chunk has 100 bytes
  many.patchOfBaseFace.assign(many.baseFaces, 0);
  CHECK_THAT(refusal(many), Catch::Contains("6465 base faces in a base chunk of 100 bytes"));

  // Fetch steps past the streams.
  BundleIndex bad = index;
  bad.fetchOrder[1].stream = 3;
  CHECK_THAT(refusal(bad), Catch::Contains("fetch step stream 3 above 2"));
  bad = index;
  bad.fetchOrder[1].bytes = 201;  // past the seam's 200 bytes
  CHECK_THAT(refusal(bad), Catch::Contains("fetch step bytes of stream 2 201 above 200"));

  // Records that claim more than the index holds.
  bad = index;
  bad.patches.clear();
  bad.seams.clear();
  bad.fetchOrder.clear();
  CHECK_THAT(refusal(bad), Catch::Contains("0 patches"));
}

TEST_CASE("every truncation of a header and index fails cleanly", "[bundle]") {
  const std::vector<uint8_t> good = writeBundleHeaderAndIndex(GENERATE(sampleIndex(), sampleWithTail()));
  for (size_t n = 0; n < good.size(); ++n) {
    auto r = readBundleIndex(good.data(), n);
    CHECK_FALSE(r.ok());
  }
  // And every shortened index, resealed: the reader runs out of bytes somewhere inside.
  for (size_t n = kBundleHeaderSize; n < good.size(); ++n) {
    std::vector<uint8_t> b(good.begin(), good.begin() + n);
    reseal(&b, int64_t(n) - int64_t(good.size()));
    CHECK_FALSE(readBundleIndex(b.data(), b.size()).ok());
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
  index.remesh.repairs = kRepairWelded | kRepairReoriented | kRepairSplitVertices | kRepairOrientationCuts;
  index.remesh.targetVertices = 4321;
  std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  REQUIRE(back->hasRemesh);
  CHECK(back->remesh.psnr == 81.5);
  CHECK(back->remesh.inputDiagonal == 2.25);
  CHECK(back->remesh.normalShare == 0.93f);
  CHECK(back->remesh.minAngleDegrees == 3.5f);
  CHECK(back->remesh.flippedFaces == 7);
  CHECK(back->remesh.repairs == (kRepairWelded | kRepairReoriented | kRepairSplitVertices | kRepairOrientationCuts));
  CHECK(back->remesh.targetVertices == 4321);
  CHECK(back->patches.size() == 2);

  // The section is the index's last 4 + 1 + 40 bytes. An unknown tag is skipped; a
  // length past the index is refused; a longer known section is read from its start.
  const size_t section = bytes.size() - kRemeshSectionSize - 5;
  std::vector<uint8_t> unknown = bytes;
  unknown[section] ^= 0x20;  // another tag
  reseal(&unknown);
  auto fromUnknown = readBundleIndex(unknown.data(), unknown.size());
  REQUIRE(fromUnknown.ok());
  CHECK_FALSE(fromUnknown->hasRemesh);
  REQUIRE(fromUnknown->extensions.size() == 1);
  CHECK(fromUnknown->extensions[0].bytes.size() == kRemeshSectionSize);

  std::vector<uint8_t> tooLong = bytes;
  tooLong[section + 4] = 41;
  reseal(&tooLong);
  CHECK_THAT(refusal(tooLong), Catch::Contains("extension section of 41 bytes, 40 left in the index"));

  std::vector<uint8_t> later = spliced(bytes, section + 4, 1, {44});
  later.insert(later.end(), {9, 9, 9, 9});
  reseal(&later, 4);
  auto fromLater = readBundleIndex(later.data(), later.size());
  REQUIRE(fromLater.ok());
  CHECK(fromLater->hasRemesh);
  CHECK(fromLater->remesh.targetVertices == 4321);

  std::vector<uint8_t> trailing = bytes;
  trailing.push_back(0);
  reseal(&trailing, 1);
  CHECK_THAT(refusal(trailing), Catch::Contains("1 bytes after the last section"));
}

TEST_CASE("patch ids cost little in runs, nothing for one patch", "[bundle]") {
  // An index with `patches` patch streams and no seams; base face f in patch f % patches.
  auto withPatches = [](uint32_t patches, uint32_t baseFaces) {
    BundleIndex index = sampleIndex();
    index.baseFaces = baseFaces;
    index.chunks.resize(1);
    index.chunks[0].length = 1000;
    index.patches.assign(patches, sampleIndex().patches[0]);
    for (uint32_t p = 0; p < patches; ++p) {
      index.chunks.push_back({ChunkKind::kPatchStream, p, 0, 5000});
      index.patches[p].chunk = p + 1;
    }
    index.seams.clear();
    index.fetchOrder.clear();
    index.patchOfBaseFace.resize(baseFaces);
    for (uint32_t f = 0; f < baseFaces; ++f) index.patchOfBaseFace[f] = f % patches;
    return index;
  };
  const size_t onePatch = writeBundleHeaderAndIndex(withPatches(1, 1000)).size();
  CHECK(writeBundleHeaderAndIndex(withPatches(1, 2000)).size() == onePatch);  // no partition bytes
  for (const uint32_t patches : {1u, 2u, 3u, 5u, 16u, 17u, 300u}) {
    INFO(patches << " patches");
    const BundleIndex index = withPatches(patches, 1000);
    const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
    auto back = readBundleIndex(bytes.data(), bytes.size());
    REQUIRE(back.ok());
    CHECK(back->patchOfBaseFace == index.patchOfBaseFace);
    // In runs (faces of a patch in a row, as Draco's order mostly has them), a face
    // without a change costs a fraction of a bit.
    BundleIndex runs = index;
    for (uint32_t f = 0; f < 1000; ++f) runs.patchOfBaseFace[f] = f * patches / 1000;
    const std::vector<uint8_t> runBytes = writeBundleHeaderAndIndex(runs);
    auto runBack = readBundleIndex(runBytes.data(), runBytes.size());
    REQUIRE(runBack.ok());
    CHECK(runBack->patchOfBaseFace == runs.patchOfBaseFace);
    int bits = 0;
    while ((1u << bits) < patches) ++bits;
    CHECK(runBytes.size() <= bytes.size());
    if (patches > 1 && patches < 128) {
      // Its length varint after the two 1-byte counts: at most a quarter bit a face, the
      // ids and the range coder's last bytes.
      const size_t partitionBytes = 1 + runBytes[kCountsAt + 2];
      CHECK(partitionBytes <= 1000 / 8 / 4 + patches * (bits + 1) / 8 + 6);
    }
  }
  // Returns to the patch before cost about a bit, not an id: A B A B ... in runs of 10.
  BundleIndex alternating = withPatches(300, 1000), spread = alternating;
  for (uint32_t f = 0; f < 1000; ++f) {
    alternating.patchOfBaseFace[f] = (f / 10) % 2;
    spread.patchOfBaseFace[f] = (f / 10) % 100;
  }
  CHECK(writeBundleHeaderAndIndex(alternating).size() + 100 * 7 / 8 < writeBundleHeaderAndIndex(spread).size());

  // A face naming a patch past the count is refused.
  const BundleIndex three = withPatches(3, 20);
  const std::vector<uint8_t> b = writeBundleHeaderAndIndex(three);
  const std::vector<uint8_t> bad =
      spliced(b, kCountsAt + 2, size_t(b[kCountsAt + 2]) + 1,
              codedPartition(2, 3, std::vector<std::array<uint32_t, 3>>(19, {0, 0, 0}), {}));
  CHECK_THAT(refusal(bad), Catch::Contains("base face 0 names patch 3 of 3"));
}

TEST_CASE("doubling tables: points from the length, stored as errors alone", "[bundle]") {
  CHECK(doublingTruncationBytes(0) == std::vector<uint32_t>{0});
  CHECK(doublingTruncationBytes(4) == std::vector<uint32_t>{0, 4});
  CHECK(doublingTruncationBytes(16) == std::vector<uint32_t>{0, 16});
  CHECK(doublingTruncationBytes(17) == std::vector<uint32_t>{0, 16, 17});
  CHECK(doublingTruncationBytes(300) == std::vector<uint32_t>{0, 16, 32, 64, 128, 256, 300});
  // A cut stream's points are the whole stream's before the cut, then the cut.
  const std::vector<uint32_t> whole = doublingTruncationBytes(5000), cut = doublingTruncationBytes(300);
  CHECK(std::equal(cut.begin(), cut.end() - 1, whole.begin()));

  // The same table as explicit points costs its count and byte increments more.
  const BundleIndex index = sampleIndex();
  BundleIndex explicitPoints = index;
  explicitPoints.patches[1].truncation[3].bytes = 65;  // no longer the doubling points
  CHECK(writeBundleHeaderAndIndex(explicitPoints).size() >= writeBundleHeaderAndIndex(index).size() + 1 + 6);
}

TEST_CASE("a seam's box and cone, when its patches' together, are implied", "[bundle]") {
  BundleIndex index = sampleIndex();
  index.patches[1].boxMin = {0, -2, -3};
  index.patches[1].boxMax = {1, 2, 2};
  index.seams[0].boxMin = {-1, -2, -3};  // patch 0's and patch 1's together
  index.seams[0].boxMax = {1, 2, 3};
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  CHECK(back->seams[0].boxMin == index.seams[0].boxMin);
  CHECK(back->seams[0].boxMax == index.seams[0].boxMax);
  // Its cone: the patches' together (here both the same cone), which holds its own.
  StreamRecord both;
  setUnionCone(back->patches[0], back->patches[1], &both);
  CHECK(back->seams[0].coneAxis == both.coneAxis);
  CHECK(back->seams[0].coneCos == both.coneCos);
  CHECK(back->seams[0].coneCos <= index.seams[0].coneCos);
  CHECK(writeBundleHeaderAndIndex(*back) == bytes);
  // A seam cone outside the patches' is stored, box and all.
  BundleIndex turned = index;
  turned.seams[0].coneAxis = {1, 0, 0};
  CHECK(writeBundleHeaderAndIndex(turned).size() == bytes.size() + 9);
  // Any other box is stored with its cone: nine bytes more, and read back as given.
  BundleIndex other = index;
  other.seams[0].boxMax = {0.5f, 2, 3};
  const std::vector<uint8_t> stored = writeBundleHeaderAndIndex(other);
  CHECK(stored.size() == bytes.size() + 9);
  auto otherBack = readBundleIndex(stored.data(), stored.size());
  REQUIRE(otherBack.ok());
  CHECK(otherBack->seams[0].boxMax[0] >= 0.5f);
  CHECK(otherBack->seams[0].boxMax[0] < 1.0f);
  // A patch may not claim it (it has no two patches).
  const size_t flagsAt = fieldAt(index, [&] {
    BundleIndex x = index;
    x.patches[0].filter = 0;
    return x;
  }());
  std::vector<uint8_t> b = bytes;
  b[flagsAt] |= 0x80;
  reseal(&b);
  CHECK_THAT(refusal(b), Catch::Contains("patch 0: unknown flags"));
}

TEST_CASE("a union cone holds both cones, and is one of them when it holds the other", "[bundle]") {
  auto cone = [](std::array<float, 3> axis, double angle) {
    StreamRecord r;
    r.coneAxis = axis;
    r.coneCos = float(std::cos(angle));
    return r;
  };
  auto angleOf = [](const std::array<float, 3>& a, const std::array<float, 3>& b) {
    double na = 0, nb = 0, d = 0;
    for (int k = 0; k < 3; ++k) {
      na += double(a[k]) * a[k];
      nb += double(b[k]) * b[k];
      d += double(a[k]) * b[k];
    }
    return std::acos(std::clamp(d / std::sqrt(na * nb), -1.0, 1.0));
  };
  // Holds: every direction of either cone is within the union's half-angle of its axis.
  auto holds = [&](const StreamRecord& u, const StreamRecord& c) {
    if (u.coneCos <= -1) return true;
    return angleOf(u.coneAxis, c.coneAxis) + std::acos(double(c.coneCos)) <= std::acos(double(u.coneCos)) + 1e-9;
  };
  const std::array<std::array<float, 3>, 5> axes{
      {{0, 0, 1}, {1, 0, 0}, {0.6f, 0.8f, 0}, {-1, 0, 0.1f}, {0, -0.3f, -1}}};
  for (const auto& a : axes)
    for (const auto& b : axes)
      for (const double ta : {0.0, 0.1, 0.7, 1.5})
        for (const double tb : {0.0, 0.3, 1.2}) {
          const StreamRecord x = cone(a, ta), y = cone(b, tb);
          StreamRecord u;
          setUnionCone(x, y, &u);
          INFO("ta " << ta << " tb " << tb);
          CHECK(holds(u, x));
          CHECK(holds(u, y));
          // No wider than the two side by side, plus the slack (a float cosine near 1
          // resolves angles of about 3e-4 rad).
          if (u.coneCos > -1)
            CHECK(std::acos(double(u.coneCos)) <= std::max({ta, tb, (angleOf(a, b) + ta + tb) / 2}) + 4e-4);
        }
  // One inside the other: the union is the outer one, a little wider.
  StreamRecord u;
  setUnionCone(cone({0, 0, 1}, 1.0), cone({0, 0.1f, 1}, 0.2), &u);
  CHECK(u.coneAxis == std::array<float, 3>{0, 0, 1});
  CHECK(std::acos(double(u.coneCos)) == Approx(1.0 + 2e-5).margin(1e-6));
  // Opposite cones: every direction.
  setUnionCone(cone({0, 0, 1}, 1.2), cone({0, 0, -1}, 1.2), &u);
  CHECK(u.coneCos == -1);
}

TEST_CASE("a mesh box of subnormal extent still gives box codes", "[bundle]") {
  // 255 / extent overflows to infinity there; codes come from a division instead.
  BundleIndex index = sampleIndex();
  index.boxMin = {0, 0, -3};
  index.boxMax = {1e-320, 1e-320, 3};
  for (StreamRecord* r : {&index.patches[0], &index.patches[1], &index.seams[0]}) {
    r->boxMin = {0, 0, -1};
    r->boxMax = {0, 0, 1};
  }
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  auto back = readBundleIndex(bytes.data(), bytes.size());
  REQUIRE(back.ok());
  for (uint32_t s = 0; s < 3; ++s) {
    CHECK(back->stream(s).boxMin[2] <= -1.0f);
    CHECK(back->stream(s).boxMax[2] >= 1.0f);
    CHECK(back->stream(s).boxMin[0] == 0.0f);
  }
  CHECK(writeBundleHeaderAndIndex(*back) == bytes);
}

TEST_CASE("a bundle's first bytes tell its sizes, then the base's range, before the whole index", "[bundle]") {
  const BundleIndex index = sampleIndex();
  const std::vector<uint8_t> bytes = writeBundleHeaderAndIndex(index);
  const size_t baseFieldsEnd = kBundleHeaderSize + 24;  // the mesh description's base length and CRC
  for (size_t n = 0; n <= bytes.size(); ++n) {
    INFO(n << " first bytes");
    auto prefix = readBundlePrefix(bytes.data(), n);
    REQUIRE(prefix.ok());
    if (n < kBundleHeaderSize) {
      CHECK(prefix->needed == kBundleHeaderSize);
      CHECK_FALSE(prefix->hasBase);
      continue;
    }
    CHECK(prefix->headerAndIndexSize == bytes.size());
    CHECK(prefix->fileSize == index.fileSize);
    CHECK(prefix->hasBase == (n >= baseFieldsEnd));
    CHECK(prefix->needed == (n >= baseFieldsEnd ? 0 : baseFieldsEnd));
    if (!prefix->hasBase) continue;
    CHECK(prefix->base.offset == index.chunks[0].offset);
    CHECK(prefix->base.length == index.chunks[0].length);
    CHECK(prefix->base.crc32 == index.chunks[0].crc32);
  }
  // The header is checked as bundleHeaderAndIndexSize checks it.
  std::vector<uint8_t> damaged = bytes;
  damaged[0] ^= 1;
  CHECK_THAT(readBundlePrefix(damaged.data(), damaged.size()).status().message(),
             Catch::Contains("not a Patchwave bundle"));
  damaged = bytes;
  damaged[12] ^= 1;
  CHECK_THAT(readBundlePrefix(damaged.data(), damaged.size()).status().message(), Catch::Contains("CRC mismatch"));
  // A base the file cannot hold, or too short for its own wrapper, is not named (the
  // index's CRC, which would refuse it, needs the whole index).
  for (const uint32_t length : {uint32_t(index.fileSize), uint32_t(kBaseChunkHeaderSize - 1)}) {
    std::vector<uint8_t> b = bytes;
    std::memcpy(b.data() + kBundleHeaderSize + 16, &length, 4);
    auto prefix = readBundlePrefix(b.data(), b.size());
    REQUIRE(prefix.ok());
    CHECK_FALSE(prefix->hasBase);
    CHECK(prefix->needed == 0);
  }
}
