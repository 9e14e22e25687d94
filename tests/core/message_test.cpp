#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <string>

#include "core/message.h"

using namespace patchwave;

TEST_CASE("str joins text and integers as std::to_string and + do", "[core]") {
  const std::string name = "patch 3";
  CHECK(str(name, ": ", 900, " of ", uint64_t(1021), " bytes received") == "patch 3: 900 of 1021 bytes received");
  CHECK(str("") == "");
  CHECK(str(0) == std::to_string(0));
  CHECK(str(uint8_t(255), " ", int8_t(-128)) == "255 -128");
  CHECK(str(-7, ".", std::numeric_limits<int64_t>::min()) ==
        "-7." + std::to_string(std::numeric_limits<int64_t>::min()));
  CHECK(str(std::numeric_limits<uint64_t>::max()) == std::to_string(std::numeric_limits<uint64_t>::max()));
  CHECK(str(size_t(12), "-bit") == "12-bit");
}
