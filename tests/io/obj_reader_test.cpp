#include <catch2/catch.hpp>

#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;

TEST_CASE("OBJ: quads, negative indices, corner forms, skipped lines", "[io][obj]") {
  const std::string text =
      "# a cube side and a triangle\n"
      "mtllib cube.mtl\no side\n"
      "v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\n"
      "vt 0 0\nvn 0 0 1\n"
      "v +0 1 -0e0   # trailing comment\n"
      "g group\nusemtl red\ns off\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
      "v 0.5 0.5 1\n"
      "f -1 -4//1 -5/1\n"
      "l 1 2\n"
      "\n";
  auto r = readFile("quads.obj", text);
  REQUIRE(r.ok());
  REQUIRE(r->vertexCount() == 5);
  CHECK(r->positions[3] == Vec3(0, 1, 0));
  CHECK(r->positions[4] == Vec3(0.5, 0.5, 1));
  REQUIRE(r->faceCount() == 3);
  CHECK(r->triangles[0] == Triangle{0, 1, 2});
  CHECK(r->triangles[1] == Triangle{0, 2, 3});
  CHECK(r->triangles[2] == Triangle{4, 1, 0});
}

TEST_CASE("OBJ: no final newline, CRLF, degenerate polygons dropped", "[io][obj]") {
  auto r = readFile("crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 2\r\nf 1 2 3");
  REQUIRE(r.ok());
  CHECK(r->triangles == std::vector<Triangle>{{0, 1, 2}});
}

TEST_CASE("OBJ error: face index out of range", "[io][obj][errors]") {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  checkFileError("range.obj", v + "f 1 2 4\n", "line 4: face index 4 out of range (3 vertices defined so far)");
  checkFileError("relative.obj", v + "f -1 -2 -4\n", "line 4: face index -4 out of range");
  checkFileError("forward.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", "line 3: face index 3 out of range");
  checkFileError("zero.obj", v + "f 0 1 2\n", "line 4: face index 0 (OBJ indices start at 1)");
}

TEST_CASE("OBJ error: malformed and non-finite numbers, short faces, no faces", "[io][obj][errors]") {
  checkFileError("malformed.obj", "v 0 0 0\nv 1 0,5 0\n", "line 2: malformed number '0,5'");
  checkFileError("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\n", "line 3: non-finite coordinate 'nan'");
  checkFileError("inf.obj", "v 0 0 0\nv 1 -inf 0\n", "line 2: non-finite coordinate '-inf'");
  checkFileError("short_v.obj", "v 0 0\n", "line 1: a vertex needs 3 coordinates");
  checkFileError("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x/1\n", "line 4: malformed face index 'x/1'");
  checkFileError("two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 # why\n",
                 "line 4: a face with 2 vertices (at least 3 needed)");
  checkFileError("empty.obj", "# nothing\nv 0 0 0\n", "the file holds no faces: a point cloud of 1 vertex");
}
