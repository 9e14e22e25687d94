#include <catch2/catch.hpp>

#include <string>

#include "core/byte_io.h"
#include "io/mesh_builder.h"
#include "io/text_reader.h"

using namespace patchwave;
using namespace patchwave::io;

TEST_CASE("TextReader: tokens, lines, comments", "[io]") {
  TextReader t("a b # c d\n\n  e\r\nf#g\n", "t.txt", /*comments=*/true);
  std::string_view tok;
  REQUIRE(t.tokenOnLine(tok));
  CHECK(tok == "a");
  REQUIRE(t.tokenOnLine(tok));
  CHECK(tok == "b");
  CHECK_FALSE(t.tokenOnLine(tok));  // the comment ends the line
  REQUIRE(t.token(tok));
  CHECK(tok == "e");
  CHECK(t.tokenLine() == 3);
  REQUIRE(t.token(tok));
  CHECK(tok == "f");
  CHECK(t.tokenLine() == 4);
  CHECK_FALSE(t.token(tok));
  CHECK(t.error("x").message() == "t.txt: line 4: x");
  CHECK(t.errorHere("y").message() == "t.txt: line 4: y");
}

TEST_CASE("Number parsing takes whole tokens only", "[io]") {
  double d;
  CHECK((parseDouble("+1.5e3", d) && d == 1500));
  CHECK((parseDouble("-0.25", d) && d == -0.25));
  CHECK((parseDouble("nan", d) && d != d));
  CHECK_FALSE(parseDouble("1.5x", d));
  CHECK_FALSE(parseDouble("+-1", d));
  CHECK_FALSE(parseDouble("", d));
  CHECK_FALSE(parseDouble("+", d));
  CHECK_FALSE(parseDouble("0x10", d));
  int64_t i;
  CHECK((parseInteger(std::string_view("-12"), i) && i == -12));
  CHECK((parseInteger(std::string_view("+7"), i) && i == 7));
  CHECK_FALSE(parseInteger(std::string_view("7.0"), i));
  CHECK_FALSE(parseInteger(std::string_view("99999999999999999999"), i));
  uint64_t u;
  CHECK_FALSE(parseInteger(std::string_view("-1"), u));
}

TEST_CASE("ByteReader never reads past the end", "[io]") {
  const std::string bytes("\x01\x02\x03\x04\x05", 5);
  ByteReader r(bytes);
  uint32_t v;
  REQUIRE(r.read(v, Endian::kBig));
  CHECK(v == 0x01020304u);
  CHECK_FALSE(r.read(v));
  CHECK(r.offset() == 4);
  CHECK_FALSE(r.skip(2));
  CHECK(r.skip(1));
  CHECK(r.take(1) == nullptr);
  CHECK(locatedError("b.bin", "byte", 3, "bad").message() == "b.bin: byte 3: bad");
}
