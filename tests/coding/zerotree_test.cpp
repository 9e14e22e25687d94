#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include "coding/coding.h"
#include "coding_test_data.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

struct Case {
  std::string name;
  Hierarchy h;
  std::vector<Vec3> details;
  QuantizerParams params;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  QuantizerParams p;
  p.step = 1e-3;
  auto add = [&](std::string name, const TriMesh& base, int levels, int kind) {
    Case c{std::move(name), test::hierarchyOf(base, levels), {}, p};
    switch (kind) {
      case 0:
        c.details = test::randomDetails(c.h, test::Shape::kLaplace, 0.02, 17);
        break;
      case 1:
        c.details = test::randomDetails(c.h, test::Shape::kGauss, 0.01, 23);
        break;
      case 2:
        c.details.assign(coefficientCount(c.h), Vec3::Zero());
        break;
      case 3:
        c.details = test::spikeDetails(c.h, coefficientCount(c.h) - 5, Vec3(0.3, -0.02, 0.005));
        break;
      default:
        c.details = test::surfaceDetails(c.h, base.positions);
        break;
    }
    out.push_back(std::move(c));
  };
  add("icosahedron L4 laplace", test::icosahedron(), 4, 0);
  add("icosahedron L5 surface", test::icosahedron(), 5, 4);
  add("grid L4 gauss (boundary)", test::grid(3), 4, 1);
  add("torus L3 laplace", test::torus(6, 5), 3, 0);
  add("cylinder L3 gauss (two boundaries)", test::cylinder(5, 2), 3, 1);
  add("icosahedron L4 zero", test::icosahedron(), 4, 2);
  add("grid L4 spike", test::grid(3), 4, 3);
  add("octahedron L1 laplace (no sets)", test::octahedron(), 1, 0);
  add("octahedron L2 laplace (no type B)", test::octahedron(), 2, 0);
  return out;
}

QuantizedDetails quantized(const Case& c) {
  auto q = quantize(c.h, c.details, c.params);
  REQUIRE(q.ok());
  return std::move(q).value();
}

using Snapshot = std::array<std::vector<double>, 3>;

Snapshot snapshotOf(const ZerotreeView& v) {
  Snapshot s;
  for (int c = 0; c < 3; ++c) {
    s[c].resize(v.coefficientCount());
    for (uint32_t k = 0; k < v.coefficientCount(); ++k) s[c][k] = v.value(c, k);
  }
  return s;
}

struct Encoded {
  ZerotreeStream stream;
  std::vector<Snapshot> snapshots;  // one per truncation point, in order
  std::vector<uint64_t> snapshotDecisions;
};

Encoded encode(const Case& c, const std::vector<uint32_t>& roots, const ZerotreeOptions& options = {}) {
  Encoded e;
  const QuantizedDetails q = quantized(c);
  auto s = encodeZerotree(c.h, roots, q, options, [&](const TruncationPoint& p, const ZerotreeView& v) {
    e.snapshots.push_back(snapshotOf(v));
    e.snapshotDecisions.push_back(p.decisions);
  });
  REQUIRE(s.ok());
  e.stream = std::move(s).value();
  return e;
}

ZerotreeDecoder decoderFor(const Hierarchy& h, const std::vector<uint32_t>& roots) {
  auto d = ZerotreeDecoder::create(h, roots);
  REQUIRE(d.ok());
  return std::move(d).value();
}

// Decodes the first `size` bytes, finishing when they are the whole stream.
ZerotreeDecoder decodePrefix(const Hierarchy& h, const std::vector<uint32_t>& roots, const std::vector<uint8_t>& bytes,
                             size_t size, uint64_t limit = UINT64_MAX) {
  ZerotreeDecoder d = decoderFor(h, roots);
  d.setDecisionLimit(limit);
  REQUIRE(d.feed(bytes.data(), size).ok());
  if (size == bytes.size()) REQUIRE(d.finish().ok());
  return d;
}

size_t differences(const Snapshot& a, const Snapshot& b) {
  size_t n = 0;
  for (int c = 0; c < 3; ++c)
    for (size_t k = 0; k < a[c].size(); ++k) n += a[c][k] != b[c][k];
  return n;
}

}  // namespace

TEST_CASE("zerotree: the whole stream decodes every quantised value", "[coding][zerotree]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    const QuantizedDetails q = quantized(c);
    const auto roots = baseRoots(c.h);
    for (int variant = 0; variant < 4; ++variant) {
      ZerotreeOptions options;
      if (variant == 1) options.order = PassOrder::kComponentMajor;
      if (variant == 2) options.contexts = ContextMode::kSingle;
      if (variant == 3) options.contexts = ContextMode::kFull;  // fresh models, not primed
      auto s = encodeZerotree(c.h, roots, q, options);
      REQUIRE(s.ok());
      ZerotreeDecoder d = decodePrefix(c.h, roots, s->bytes, s->bytes.size());
      CHECK(d.done());
      CHECK(d.decisions() == s->points.back().decisions);
      CHECK(d.planes() == s->planes);
      size_t wrong = 0;
      for (int comp = 0; comp < 3; ++comp)
        for (uint32_t k = 0; k < coefficientCount(c.h); ++k) {
          const int32_t v = q.q[comp][k];
          const double expected = v == 0 ? 0.0 : v > 0 ? v + 0.5 : v - 0.5;
          wrong += d.view().value(comp, k) != expected;
        }
      CHECK(wrong == 0);
      // Dequantised: each value within half a step (world units at its level) of the input.
      std::vector<Vec3> rec;
      d.view().dequantized(c.params, &rec);
      size_t far = 0;
      for (uint32_t k = 0; k < rec.size(); ++k) {
        const int j = coefficientLevel(c.h, k);
        for (int comp = 0; comp < 3; ++comp) {
          const double cell = std::ldexp(c.params.step, j - (comp == 0 ? c.params.normalShift : 0));
          far += std::fabs(rec[k][comp] - c.details[k][comp]) > cell * (q.q[comp][k] == 0 ? 1.0 : 0.5) * (1 + 1e-9);
        }
      }
      CHECK(far == 0);
    }
  }
}

TEST_CASE("zerotree: every truncation point's prefix decodes the encoder's state", "[coding][zerotree]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    const auto roots = baseRoots(c.h);
    const Encoded e = encode(c, roots);
    const auto& pts = e.stream.points;
    REQUIRE(pts.size() == e.snapshots.size());
    REQUIRE(pts.size() >= 1);
    CHECK(pts.front().decisions == 0);
    CHECK(pts.back().bytes == e.stream.bytes.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      INFO("point " << i << " of " << pts.size() << ": " << pts[i].bytes << " B, " << pts[i].decisions << " decisions");
      CHECK(e.snapshotDecisions[i] == pts[i].decisions);
      if (i > 0) {
        CHECK(pts[i].bytes >= pts[i - 1].bytes);
        CHECK(pts[i].decisions > pts[i - 1].decisions);
      }
      // Exactly P bytes (no finish unless P is the whole stream) reach the point...
      ZerotreeDecoder free = decodePrefix(c.h, roots, e.stream.bytes, pts[i].bytes);
      CHECK(free.decisions() >= pts[i].decisions);
      // ...and stopped there, the reconstruction is the encoder's.
      ZerotreeDecoder held = decodePrefix(c.h, roots, e.stream.bytes, pts[i].bytes, pts[i].decisions);
      CHECK(held.decisions() == pts[i].decisions);
      CHECK(differences(snapshotOf(held.view()), e.snapshots[i]) == 0);
    }
  }
}

TEST_CASE("zerotree: feeding in random pieces equals feeding whole", "[coding][zerotree]") {
  std::mt19937 rng(99);
  for (const Case& c : cases()) {
    INFO(c.name);
    const auto roots = baseRoots(c.h);
    const Encoded e = encode(c, roots);
    const std::vector<uint8_t>& bytes = e.stream.bytes;
    ZerotreeDecoder whole = decodePrefix(c.h, roots, bytes, bytes.size());
    for (int mode = 0; mode < 3; ++mode) {
      ZerotreeDecoder d = decoderFor(c.h, roots);
      size_t given = 0;
      size_t point = 0, checkedPoints = 0;
      while (given < bytes.size()) {
        size_t n = mode == 0 ? 1 : mode == 1 ? 1 + rng() % 100 : 1 + rng() % 7;
        n = std::min(n, bytes.size() - given);
        // Pass through each truncation point on the way, and compare there.
        while (point < e.stream.points.size() && e.stream.points[point].bytes <= given) ++point;
        if (point < e.stream.points.size() && given + n >= e.stream.points[point].bytes &&
            e.stream.points[point].bytes < bytes.size())
          n = e.stream.points[point].bytes - given;
        // Feed from a fresh copy so the decoder cannot rely on earlier pieces' memory.
        std::vector<uint8_t> piece(bytes.begin() + given, bytes.begin() + given + n);
        REQUIRE(d.feed(piece).ok());
        given += n;
        piece.assign(piece.size(), 0xee);
        if (point < e.stream.points.size() && given == e.stream.points[point].bytes && given < bytes.size()) {
          ZerotreeDecoder ref = decodePrefix(c.h, roots, bytes, given);
          CHECK(d.decisions() == ref.decisions());
          CHECK(differences(snapshotOf(d.view()), snapshotOf(ref.view())) == 0);
          ++checkedPoints;
        }
      }
      REQUIRE(d.finish().ok());
      CHECK(d.done());
      CHECK(d.decisions() == whole.decisions());
      CHECK(differences(snapshotOf(d.view()), snapshotOf(whole.view())) == 0);
      CHECK(checkedPoints + 2 >= std::min<size_t>(e.stream.points.size(), 3));
    }
  }
}

TEST_CASE("zerotree: error falls as the prefix grows", "[coding][zerotree]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    const auto roots = baseRoots(c.h);
    const Encoded e = encode(c, roots);
    const auto& pts = e.stream.points;
    size_t increases = 0;
    for (size_t i = 1; i < pts.size(); ++i) increases += pts[i].error > pts[i - 1].error;
    CHECK(increases == 0);
    const double total = test::squaredError(c.h, c.details, std::vector<Vec3>(c.details.size(), Vec3::Zero()));
    if (total == 0) {
      CHECK(pts.back().error == 0);
      continue;
    }
    // The estimate starts at the exact energy.
    CHECK(pts.front().error == Approx(total).epsilon(1e-9));
    // Actual squared error at 10 increasing prefix lengths.
    std::vector<double> actual;
    for (int i = 1; i <= 10; ++i) {
      const size_t size =
          ZerotreeDecoder::kHeaderSize + (e.stream.bytes.size() - ZerotreeDecoder::kHeaderSize) * i / 10;
      ZerotreeDecoder d = decodePrefix(c.h, roots, e.stream.bytes, size);
      std::vector<Vec3> rec;
      d.view().dequantized(c.params, &rec);
      actual.push_back(test::squaredError(c.h, rec, c.details));
    }
    size_t up = 0;
    for (size_t i = 1; i < actual.size(); ++i) up += actual[i] > actual[i - 1] * 1.0001;
    CHECK(up <= 2);
    CHECK(actual.back() < 0.5 * total);
    CHECK(actual.back() <= actual.front());
    // The final estimate (cell^2 / 12 per coded value) is close to the actual final error.
    CHECK(pts.back().error == Approx(actual.back()).epsilon(0.35));
  }
}

TEST_CASE("zerotree: a subset of roots codes only its trees", "[coding][zerotree]") {
  const Case c{"icosahedron L4", test::hierarchyOf(test::icosahedron(), 4), {}, {}};
  Case data = c;
  data.details = test::randomDetails(c.h, test::Shape::kLaplace, 0.02, 5);
  data.params.step = 1e-3;
  const QuantizedDetails q = quantized(data);
  std::vector<uint32_t> roots;
  for (uint32_t e = 0; e < c.h.edgeCount(0); e += 3) roots.push_back(e);
  // One more root at level 1 whose parent is not a root.
  uint32_t child[4];
  c.h.edgeChildren(0, 1, child);
  const uint32_t levelOneRoot = c.h.vertexCount(1) - 12 + child[2];
  roots.push_back(levelOneRoot);
  auto s = encodeZerotree(c.h, roots, q);
  REQUIRE(s.ok());
  ZerotreeDecoder d = decodePrefix(c.h, roots, s->bytes, s->bytes.size());
  REQUIRE(d.done());
  // In the trees: exact; outside: untouched zeros.
  std::vector<uint8_t> inTree(coefficientCount(c.h), 0);
  std::vector<uint32_t> stack = roots;
  while (!stack.empty()) {
    const uint32_t k = stack.back();
    stack.pop_back();
    inTree[k] = 1;
    const int j = coefficientLevel(c.h, k);
    if (j + 1 >= c.h.levels()) continue;
    uint32_t ch[4];
    const int n = c.h.edgeChildren(j, k - (c.h.vertexCount(j) - 12), ch);
    for (int i = 0; i < n; ++i) stack.push_back(ch[i] + c.h.vertexCount(j + 1) - 12);
  }
  size_t wrong = 0, inside = 0;
  for (uint32_t k = 0; k < inTree.size(); ++k)
    for (int comp = 0; comp < 3; ++comp) {
      const int32_t v = inTree[k] ? q.q[comp][k] : 0;
      inside += inTree[k];
      wrong += d.view().value(comp, k) != (v == 0 ? 0.0 : v > 0 ? v + 0.5 : v - 0.5);
    }
  CHECK(wrong == 0);
  CHECK(inside > 0);
  CHECK(inside < 3 * inTree.size() / 2);
  // Changing a coefficient outside the trees leaves the stream as it is.
  QuantizedDetails other = q;
  for (uint32_t k = 0; k < inTree.size(); ++k)
    if (!inTree[k]) other.q[0][k] = 12345;
  auto s2 = encodeZerotree(c.h, roots, other);
  REQUIRE(s2.ok());
  CHECK(s2->bytes == s->bytes);
  // Bad roots.
  CHECK_FALSE(ZerotreeDecoder::create(c.h, {0, 0}).ok());
  CHECK_FALSE(ZerotreeDecoder::create(c.h, {1, levelOneRoot}).ok());  // below root 1
  CHECK_FALSE(ZerotreeDecoder::create(c.h, {coefficientCount(c.h)}).ok());
  CHECK_FALSE(encodeZerotree(c.h, {0, 0}, q).ok());
}

TEST_CASE("zerotree: absurd headers give clear errors", "[coding][zerotree]") {
  const Hierarchy h = test::hierarchyOf(test::icosahedron(), 3);
  const auto roots = baseRoots(h);
  auto errorOf = [&](std::vector<uint8_t> bytes, bool finish = true) {
    ZerotreeDecoder d = decoderFor(h, roots);
    Status s = d.feed(bytes);
    if (s.ok() && finish) s = d.finish();
    return s;
  };
  CHECK(errorOf({1, 5, 5, 5}, false).ok());
  const Status planes = errorOf({1, 31, 0, 0});
  CHECK(planes.code() == StatusCode::kFormatError);
  CHECK(planes.message().find("bit-planes") != std::string::npos);
  CHECK(errorOf({1, 0, 200, 0}).code() == StatusCode::kFormatError);
  CHECK(errorOf({0, 1, 1, 1}).message().find("version") != std::string::npos);
  CHECK(errorOf({1 | 0x80, 1, 1, 1}).code() == StatusCode::kFormatError);
  const Status shortHeader = errorOf({1, 3});
  CHECK(shortHeader.code() == StatusCode::kFormatError);
  CHECK(shortHeader.message().find("header") != std::string::npos);
  // The header alone (planes > 0, no body) is a cut stream.
  CHECK_FALSE(errorOf({1, 3, 3, 3}).ok());
  // An all-zero stream is just its header.
  CHECK(errorOf({1, 0, 0, 0}).ok());
  // Errors stay.
  ZerotreeDecoder d = decoderFor(h, roots);
  CHECK_FALSE(d.feed(std::vector<uint8_t>{1, 99, 0, 0}).ok());
  CHECK_FALSE(d.feed(std::vector<uint8_t>{1, 2, 3}).ok());
  CHECK_FALSE(d.status().ok());
}

TEST_CASE("zerotree: garbage never crashes and memory stays bounded", "[coding][zerotree]") {
  const Hierarchy h = test::hierarchyOf(test::icosahedron(), 4);
  const auto roots = baseRoots(h);
  const size_t coefficients = coefficientCount(h);
  std::mt19937 rng(2024);
  size_t errors = 0, completed = 0;
  for (int trial = 0; trial < 60; ++trial) {
    ZerotreeDecoder d = decoderFor(h, roots);
    const size_t before = d.memoryBytes();
    std::vector<uint8_t> junk(1 + rng() % 3000);
    for (auto& b : junk) b = uint8_t(rng());
    if (trial % 2 == 0) {  // a plausible header in front of the garbage
      junk.resize(std::max<size_t>(junk.size(), 4));
      junk[0] = 1;
      for (int c = 1; c < 4; ++c) junk[c] = uint8_t(rng() % 31);
    }
    Status s = Status::Ok();
    for (size_t at = 0; at < junk.size() && s.ok();) {
      const size_t n = std::min<size_t>(1 + rng() % 200, junk.size() - at);
      s = d.feed(junk.data() + at, n);
      at += n;
    }
    if (s.ok()) s = d.finish();
    errors += !s.ok();
    completed += d.done();
    CHECK(d.memoryBytes() == before);
    CHECK(d.memoryBytes() < 200 * coefficients + 4096);
    CHECK(d.bytesConsumed() <= junk.size());
    // Values stay within what the header allows.
    for (int c = 0; c < 3; ++c)
      for (uint32_t k = 0; k < coefficients; ++k) REQUIRE(std::fabs(d.view().value(c, k)) < std::ldexp(1.0, 30));
  }
  CHECK(errors > 0);
}

TEST_CASE("zerotree: sparse decaying details cost far below 48 bits a coefficient", "[coding][zerotree]") {
  const Case c{"icosahedron L5", test::hierarchyOf(test::icosahedron(), 5), {}, {}};
  QuantizerParams p;
  p.step = 1e-3;
  for (int kind = 0; kind < 2; ++kind) {
    const auto details = kind == 0 ? test::randomDetails(c.h, test::Shape::kLaplace, 0.004, 9)
                                   : test::surfaceDetails(c.h, test::icosahedron().positions);
    auto q = quantize(c.h, details, p);
    REQUIRE(q.ok());
    auto s = encodeZerotree(c.h, baseRoots(c.h), *q);
    REQUIRE(s.ok());
    const double bits = 8.0 * s->bytes.size() / coefficientCount(c.h);
    INFO("bits per coefficient " << bits);
    CHECK(bits < 8);
    // Contexts help on correlated and decaying data.
    ZerotreeOptions single;
    single.contexts = ContextMode::kSingle;
    auto s1 = encodeZerotree(c.h, baseRoots(c.h), *q, single);
    REQUIRE(s1.ok());
    CHECK(s->bytes.size() < s1->bytes.size());
  }
}

TEST_CASE("zerotree: progress counters and a decision limit", "[coding][zerotree]") {
  const Case c{"torus", test::hierarchyOf(test::torus(6, 5), 3), {}, {}};
  QuantizerParams p;
  p.step = 1e-3;
  auto q = quantize(c.h, test::randomDetails(c.h, test::Shape::kLaplace, 0.02, 3), p);
  REQUIRE(q.ok());
  const auto roots = baseRoots(c.h);
  auto s = encodeZerotree(c.h, roots, *q);
  REQUIRE(s.ok());
  ZerotreeDecoder d = decoderFor(c.h, roots);
  CHECK(d.planesCompleted() == 0);
  CHECK_FALSE(d.headerRead());
  d.setDecisionLimit(100);
  REQUIRE(d.feed(s->bytes).ok());  // all bytes, held back by the limit
  CHECK(d.decisions() == 100);
  CHECK_FALSE(d.done());
  const int total = std::max({s->planes[0], s->planes[1], s->planes[2]});
  int lastPlanes = d.planesCompleted();
  CHECK(lastPlanes < total);
  for (uint64_t limit = 200; !d.done(); limit += 997) {
    d.setDecisionLimit(limit);
    REQUIRE(d.feed(nullptr, 0).ok());
    if (d.decisions() < limit) REQUIRE(d.finish().ok());
    CHECK(d.planesCompleted() >= lastPlanes);
    lastPlanes = d.planesCompleted();
  }
  CHECK(d.planesCompleted() == total);
  CHECK(d.decisions() == s->points.back().decisions);
}

TEST_CASE("zerotree: a copy previews more bytes without touching the original", "[coding][zerotree]") {
  const Hierarchy h = test::hierarchyOf(test::grid(3), 4);
  QuantizerParams p;
  p.step = 1e-3;
  auto q = quantize(h, test::randomDetails(h, test::Shape::kGauss, 0.02, 8), p);
  REQUIRE(q.ok());
  const auto roots = baseRoots(h);
  auto s = encodeZerotree(h, roots, *q);
  REQUIRE(s.ok());
  const size_t half = s->bytes.size() / 2;
  ZerotreeDecoder d = decoderFor(h, roots);
  REQUIRE(d.feed(s->bytes.data(), half).ok());
  REQUIRE(d.feed(s->bytes.data() + half, 0).ok());  // an empty piece changes nothing
  const uint64_t before = d.decisions();
  const Snapshot atHalf = snapshotOf(d.view());
  ZerotreeDecoder preview = d;
  REQUIRE(preview.feed(s->bytes.data() + half, s->bytes.size() - half).ok());
  REQUIRE(preview.finish().ok());
  CHECK(preview.done());
  CHECK(d.decisions() == before);
  CHECK(differences(snapshotOf(d.view()), atHalf) == 0);
  CHECK(differences(snapshotOf(preview.view()), atHalf) > 0);
  // The original goes on by itself to the same end.
  REQUIRE(d.feed(s->bytes.data() + half, s->bytes.size() - half).ok());
  REQUIRE(d.finish().ok());
  CHECK(differences(snapshotOf(d.view()), snapshotOf(preview.view())) == 0);
  CHECK_FALSE(d.feed(s->bytes.data(), 1).ok());  // nothing may follow finish()
}

TEST_CASE("zerotree: primed models code a short stream in fewer bytes than fresh ones", "[coding][zerotree]") {
  // Patch and seam streams are short: what every stream shares is not learnt again.
  for (const Case& c : cases()) {
    INFO(c.name);
    const QuantizedDetails q = quantized(c);
    const auto roots = baseRoots(c.h);
    ZerotreeOptions fresh, primed, counted;
    fresh.contexts = ContextMode::kFull;
    ContextCounts counts{};
    counted.contexts = ContextMode::kFull;
    counted.firstBits = &counts;
    auto a = encodeZerotree(c.h, roots, q, fresh), b = encodeZerotree(c.h, roots, q, primed),
         d = encodeZerotree(c.h, roots, q, counted);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    REQUIRE(d.ok());
    CHECK(d->bytes == a->bytes);  // counting changes nothing
    uint64_t counted_bits = 0;
    for (const auto& k : counts) counted_bits += k[0] + k[1];
    if (c.name.find("zero") == std::string::npos) CHECK(counted_bits > 0);
    CHECK(counted_bits <= uint64_t(BitModel::kWarm) * kContextModels);
    if (c.name.find("surface") != std::string::npos) CHECK(b->bytes.size() < a->bytes.size());
  }
}
