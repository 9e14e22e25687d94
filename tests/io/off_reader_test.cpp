#include <catch2/catch.hpp>

#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;

TEST_CASE("OFF: comments, blank lines, a quad, colour columns", "[io][off]") {
  const std::string text =
      "OFF\n"
      "# a square pyramid\n"
      "5 2 0\n"
      "\n"
      "0 0 0\n1 0 0   # comment\n1 1 0\n0 1 0\n0.5 0.5 1\n"
      "4 0 3 2 1 255 0 0\n"
      "3 0 1 4 0.5 0.5 0.5 1\n";
  auto r = readFile("pyramid.off", text);
  REQUIRE(r.ok());
  CHECK(r->vertexCount() == 5);
  CHECK(r->positions[4] == Vec3(0.5, 0.5, 1));
  REQUIRE(r->faceCount() == 3);
  CHECK(r->triangles[0] == Triangle{0, 3, 2});
  CHECK(r->triangles[1] == Triangle{0, 2, 1});
  CHECK(r->triangles[2] == Triangle{0, 1, 4});
}

TEST_CASE("OFF: COFF with counts on the keyword line and vertex colours", "[io][off]") {
  auto r = readFile("colour.off", "COFF 3 1 3\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n");
  REQUIRE(r.ok());
  CHECK(r->triangles == std::vector<Triangle>{{0, 1, 2}});
}

TEST_CASE("OFF error: face index out of range", "[io][off][errors]") {
  checkFileError("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
                 "line 6: face 1 of 1: vertex index 3 out of range (3 vertices)");
  checkFileError("negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
                 "line 6: face 1 of 1: vertex index -1 out of range");
}

TEST_CASE("OFF error: counts the file cannot hold", "[io][off][errors]") {
  checkFileError("claims.off", "OFF\n2147483648 1 0\n0 0 0\n",
                 "line 2: the header declares 2147483648 vertices and 1 faces");
  checkFileError("claims_faces.off", "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                 "line 2: the header declares 3 vertices and 4000000000 faces");
  checkFileError("overflow.off", "OFF\n18446744073709551616 1 0\n", "line 2: bad count");
}

TEST_CASE("OFF error: non-finite, malformed, short and missing data", "[io][off][errors]") {
  const std::string head = "OFF\n3 1 0\n";
  checkFileError("nan.off", head + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n",
                 "line 4: vertex 2 of 3 has a non-finite coordinate 'nan'");
  checkFileError("malformed.off", head + "0 0 0\n1 0 0\n0 1 z\n3 0 1 2\n",
                 "line 5: malformed number 'z' in vertex 3 of 3");
  checkFileError("short_vertex.off", head + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
                 "line 4: vertex 2 of 3 needs 3 coordinates");
  checkFileError("two.off", head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
                 "line 6: face 1 of 1 has 2 vertices (at least 3 needed)");
  checkFileError("listed.off", head + "0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
                 "line 6: face 1 of 1 declares 4 vertices but its line lists 3");
  checkFileError("ends.off", head + "0 0 0\n1 0 0\n0 1 0\n", "line 5: the file ends before face 1 of 1");
  checkFileError("no_faces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n",
                 "the file holds no faces: a point cloud of 3 vertices, which Patchwave does not code");
  checkFileError("keyword.off", "OFFICE\n3 1 0\n", "line 1: not an OFF file");
  checkFileError("binary.off", "OFF BINARY\n", "binary OFF is not supported", StatusCode::kUnsupported);
  checkFileError("four.off", "4OFF\n", "not 3-dimensional", StatusCode::kUnsupported);
}
