#include <catch2/catch.hpp>

#include <string>

#include "core/crc32.h"

using namespace patchwave;

TEST_CASE("CRC-32 matches the standard check values", "[core]") {
  const std::string check = "123456789";
  CHECK(crc32(reinterpret_cast<const uint8_t*>(check.data()), check.size()) == 0xCBF43926u);
  CHECK(crc32(nullptr, 0) == 0u);
  const std::string fox = "The quick brown fox jumps over the lazy dog";
  CHECK(crc32(reinterpret_cast<const uint8_t*>(fox.data()), fox.size()) == 0x414FA339u);
}

TEST_CASE("CRC-32 continues across pieces", "[core]") {
  std::string data(1000, '\0');
  for (size_t i = 0; i < data.size(); ++i) data[i] = char(i * 7 + 3);
  const auto* p = reinterpret_cast<const uint8_t*>(data.data());
  const uint32_t whole = crc32(p, data.size());
  uint32_t running = 0;
  for (size_t at = 0; at < data.size(); at += 37)
    running = crc32(p + at, std::min<size_t>(37, data.size() - at), running);
  CHECK(running == whole);
  data[500] ^= 1;
  CHECK(crc32(p, data.size()) != whole);
}
