#include <catch2/catch.hpp>

#include "core/byte_io.h"

using namespace patchwave;

TEST_CASE("bytes written little-endian read back", "[core]") {
  ByteWriter w;
  w.put(uint8_t(0xab));
  w.put(uint32_t(0x01020304));
  w.put(-2.5);
  w.put(uint64_t(1) << 40);
  REQUIRE(w.size() == 1 + 4 + 8 + 8);
  CHECK(w.bytes()[1] == 0x04);  // least significant first
  w.patch<uint32_t>(1, 0xdeadbeef);
  ByteReader r(w.bytes().data(), w.size());
  CHECK(r.get<uint8_t>() == 0xab);
  CHECK(r.get<uint32_t>() == 0xdeadbeefu);
  CHECK(r.get<double>() == -2.5);
  CHECK(r.get<uint64_t>() == uint64_t(1) << 40);
  CHECK_FALSE(r.failed());
  CHECK(r.remaining() == 0);
}

TEST_CASE("a reader never moves past its end", "[core]") {
  const uint8_t bytes[6] = {1, 2, 3, 4, 5, 6};
  ByteReader r(bytes, sizeof bytes);
  CHECK(r.get<uint32_t>() == 0x04030201u);
  CHECK(r.get<uint32_t>() == 0u);  // only 2 left
  CHECK(r.failed());
  CHECK(r.offset() == 4);
  CHECK(r.take(uint64_t(1) << 62) == nullptr);
  CHECK(r.offset() == 4);
  CHECK(r.take(2) != nullptr);
  CHECK(r.remaining() == 0);
}
