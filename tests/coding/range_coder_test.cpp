#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "coding/range_coder.h"

using namespace patchwave;

namespace {

// A decision sequence: each bit drawn with its model's skew, or a bypass bit.
struct Decision {
  int model;  // -1: bypass
  int bit;
};

std::vector<Decision> randomDecisions(size_t count, uint32_t seed) {
  std::mt19937 rng(seed);
  const double pOne[] = {0.02, 0.2, 0.5, 0.9, 0.999};
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Decision> out(count);
  for (auto& d : out) {
    d.model = int(rng() % 6) - 1;
    const double p = d.model < 0 ? 0.5 : pOne[d.model];
    d.bit = u(rng) < p;
  }
  return out;
}

struct Encoded {
  std::vector<uint8_t> bytes;
  std::vector<uint64_t> prefix;  // decodablePrefix() after each decision
};

Encoded encodeAll(const std::vector<Decision>& ds) {
  RangeEncoder enc;
  BitModel models[5];
  Encoded out;
  for (const Decision& d : ds) {
    if (d.model < 0)
      enc.encodeBypass(d.bit);
    else
      enc.encode(models[d.model], d.bit);
    out.prefix.push_back(enc.decodablePrefix());
  }
  enc.finish();
  out.bytes = enc.takeBytes();
  return out;
}

}  // namespace

TEST_CASE("range coder round trip in pieces of any size", "[coding][range]") {
  const auto ds = randomDecisions(20000, 7);
  const Encoded e = encodeAll(ds);
  std::mt19937 rng(3);
  for (int mode = 0; mode < 3; ++mode) {
    RangeDecoder dec;
    BitModel models[5];
    size_t given = 0;
    std::vector<uint8_t> piece;
    size_t mismatches = 0;
    for (size_t i = 0; i < ds.size(); ++i) {
      while (!dec.ready()) {
        REQUIRE(dec.unread() == 0);
        if (given == e.bytes.size()) {
          dec.finish();
          continue;
        }
        const size_t n = mode == 0 ? 1 : mode == 1 ? 1 + rng() % 100 : e.bytes.size();
        const size_t take = std::min(n, e.bytes.size() - given);
        piece.assign(e.bytes.begin() + given, e.bytes.begin() + given + take);
        given += take;
        dec.setInput(piece.data(), piece.size());
      }
      const int bit = ds[i].model < 0 ? dec.decodeBypass() : dec.decode(models[ds[i].model]);
      mismatches += bit != ds[i].bit;
      REQUIRE_FALSE(dec.corrupt());
    }
    CHECK(mismatches == 0);
    CHECK(dec.consumed() <= e.bytes.size());
    CHECK(dec.padded() <= 4);
  }
}

TEST_CASE("decodablePrefix is exactly the prefix each decision needs", "[coding][range]") {
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const auto ds = randomDecisions(3000 * seed, seed);
    const Encoded e = encodeAll(ds);
    RangeDecoder dec;
    BitModel models[5];
    uint8_t byte = 0;
    size_t given = 0, early = 0, late = 0, wrong = 0;
    for (size_t i = 0; i < ds.size(); ++i) {
      // Give bytes one at a time, only when the decoder asks.
      while (!dec.ready()) {
        if (given == e.bytes.size()) {
          dec.finish();
          continue;
        }
        byte = e.bytes[given++];
        dec.setInput(&byte, 1);
      }
      const uint64_t needed = std::min<uint64_t>(given, e.bytes.size());
      const uint64_t promised = std::min<uint64_t>(e.prefix[i], e.bytes.size());
      if (dec.finished()) {
        late += promised < e.bytes.size();  // a promise below the end never needs padding
      } else {
        early += needed < promised;  // the promise is minimal...
        late += needed > promised;   // ...and sufficient
      }
      const int bit = ds[i].model < 0 ? dec.decodeBypass() : dec.decode(models[ds[i].model]);
      wrong += bit != ds[i].bit;
    }
    CHECK(wrong == 0);
    CHECK(late == 0);
    CHECK(early == 0);
  }
}

TEST_CASE("readyFor decodes past ready() what a prefix determines, never a wrong bit", "[coding][range]") {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const auto ds = randomDecisions(2000, seed);
    const Encoded e = encodeAll(ds);
    size_t beyond = 0, prefixes = 0;
    for (size_t n = 0; n + 1 < e.bytes.size(); n += 1 + n / 8) {
      // Decisions ready() takes from the first n bytes.
      size_t exact = 0;
      while (exact < ds.size() && e.prefix[exact] <= n) ++exact;
      RangeDecoder dec;
      BitModel models[5];
      dec.setInput(e.bytes.data(), n);
      size_t i = 0, wrong = 0;
      auto modelOf = [&](size_t k) { return ds[k].model < 0 ? nullptr : &models[ds[k].model]; };
      while (i < ds.size() && dec.readyFor(modelOf(i))) {
        const int bit = ds[i].model < 0 ? dec.decodeBypass() : dec.decode(models[ds[i].model]);
        wrong += bit != ds[i].bit;
        ++i;
      }
      CHECK(wrong == 0);
      CHECK(i >= exact);
      beyond += i - exact;
      ++prefixes;
      // The rest arrives: the placeholders give way to the real bytes, every later bit right.
      dec.setInput(e.bytes.data() + n, e.bytes.size() - n);
      dec.finish();
      for (; i < ds.size(); ++i) {
        REQUIRE(dec.readyFor(modelOf(i)));
        const int bit = ds[i].model < 0 ? dec.decodeBypass() : dec.decode(models[ds[i].model]);
        wrong += bit != ds[i].bit;
      }
      CHECK(wrong == 0);
      CHECK_FALSE(dec.corrupt());
    }
    // A prefix mostly determines a few decisions past ready()'s last.
    INFO(beyond << " decisions past ready() over " << prefixes << " prefixes");
    CHECK(beyond > 2 * prefixes);
  }
}

TEST_CASE("readyFor on garbage: in pieces it stops where the whole bytes find it corrupt", "[coding][range]") {
  // A decoder given all the bytes stops at the first decision whose code is out of range;
  // one given them in pieces must not decode past it on placeholders (fuzz_stream_decoder).
  // The code register starts with the first 4 bytes against a range of 2^32 - 1: all
  // 0xff is corrupt at once. Placeholders for them must not pass for a valid code.
  std::mt19937 rng(5);
  size_t differing = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> bytes(8 + rng() % 40);
    for (uint8_t& b : bytes) b = uint8_t(rng());
    if (trial % 2 == 0) std::fill(bytes.begin(), bytes.begin() + 4, uint8_t(0xff));
    auto run = [&](size_t piece) {
      RangeDecoder dec;
      BitModel models[5];
      std::vector<int> bits;
      size_t at = 0;
      for (;;) {
        for (;;) {
          BitModel* m = bits.size() % 3 == 0 ? nullptr : &models[bits.size() % 5];
          if (!dec.readyFor(m)) break;
          if (dec.corrupt()) return bits;  // as the zerotree decoder: stop, broken
          bits.push_back(m ? dec.decode(*m) : dec.decodeBypass());
        }
        if (at == bytes.size()) return bits;
        const size_t n = std::min(piece, bytes.size() - at);
        dec.setInput(bytes.data() + at, n);
        at += n;
      }
    };
    const std::vector<int> whole = run(bytes.size());
    for (const size_t piece : {1, 2, 3, 5}) differing += run(piece) != whole;
  }
  CHECK(differing == 0);
}

TEST_CASE("range coder compresses skewed bits near their entropy", "[coding][range]") {
  std::mt19937 rng(11);
  std::bernoulli_distribution one(0.05);
  RangeEncoder enc;
  BitModel m;
  const int n = 200000;
  for (int i = 0; i < n; ++i) enc.encode(m, one(rng));
  enc.finish();
  const double entropy = -(0.05 * std::log2(0.05) + 0.95 * std::log2(0.95));
  const double bits = 8.0 * enc.bytes().size();
  CHECK(bits < 1.06 * entropy * n);  // the estimator follows the last ~32 bits: some noise
  CHECK(bits > 0.97 * entropy * n);
  // Bypass bits cost one bit each.
  RangeEncoder raw;
  for (int i = 0; i < 8000; ++i) raw.encodeBypass(int(rng() & 1));
  raw.finish();
  CHECK(raw.bytes().size() >= 1000);
  CHECK(raw.bytes().size() <= 1004);
}

TEST_CASE("range decoder on garbage: bounded reads, zero padding only after finish", "[coding][range]") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<uint8_t> junk(1 + rng() % 64);
    for (auto& b : junk) b = uint8_t(rng());
    RangeDecoder dec;
    BitModel m;
    dec.setInput(junk.data(), junk.size());
    size_t decoded = 0;
    while (dec.ready() && decoded < 100000) {
      dec.decode(m);
      ++decoded;
    }
    CHECK(dec.consumed() == junk.size());  // stopped for want of bytes, all read, none padded
    CHECK(dec.padded() == 0);
    dec.finish();
    for (int i = 0; i < 1000; ++i) {
      REQUIRE(dec.ready());
      dec.decodeBypass();
    }
    CHECK(dec.consumed() == junk.size());
    CHECK(dec.padded() > 0);
  }
  // Four 0xff bytes cannot start a valid stream.
  const uint8_t ff[4] = {0xff, 0xff, 0xff, 0xff};
  RangeDecoder dec;
  dec.setInput(ff, 4);
  CHECK(dec.ready());
  CHECK(dec.corrupt());
}

TEST_CASE("an empty decision sequence encodes to no bytes", "[coding][range]") {
  RangeEncoder enc;
  enc.finish();
  CHECK(enc.bytes().empty());
  CHECK(enc.decodablePrefix() == 0);
  RangeEncoder one;
  BitModel m;
  one.encode(m, 0);
  CHECK(one.decodablePrefix() == 4);
  one.finish();
  CHECK(one.bytes().size() <= 4);
}
