#include <catch2/catch.hpp>

#include <limits>
#include <sstream>
#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;

namespace {

std::string asciiCube() {
  const TriMesh cube = test::cube();
  std::ostringstream s;
  s << "solid cube\n";
  for (const Triangle& t : cube.triangles) {
    s << "  facet normal 0 0 0\n    outer loop\n";
    for (uint32_t v : t)
      s << "      vertex " << cube.positions[v].x() << " " << cube.positions[v].y() << " " << cube.positions[v].z()
        << "\n";
    s << "    endloop\n  endfacet\n";
  }
  s << "endsolid cube\n";
  return s.str();
}

// A binary STL whose 80-byte header begins with "solid", as some exporters write it.
std::string binaryCube(float poison = 0, int poisonTriangle = -1) {
  const TriMesh cube = test::cube();
  ByteBuilder b;
  std::string header = "solid cube, but binary";
  header.resize(80, ' ');
  b.text(header).put(uint32_t(cube.faceCount()));
  for (size_t f = 0; f < cube.faceCount(); ++f) {
    b.put(0.f).put(0.f).put(1.f);
    for (uint32_t v : cube.triangles[f])
      for (int a = 0; a < 3; ++a) b.put(int(f) == poisonTriangle && a == 1 ? poison : float(cube.positions[v][a]));
    b.put(uint16_t(0));
  }
  return b.bytes();
}

// Both readers weld the cube's 36 corners into its 8 vertices in order of first use.
void checkCube(const TriMesh& m) {
  const TriMesh cube = test::cube();
  REQUIRE(m.vertexCount() == 8);
  REQUIRE(m.faceCount() == 12);
  for (size_t f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) CHECK(m.positions[m.triangles[f][k]] == cube.positions[cube.triangles[f][k]]);
}

}  // namespace

TEST_CASE("STL ASCII: a cube welds to 8 vertices", "[io][stl]") {
  auto r = readFile("cube_ascii.stl", asciiCube());
  REQUIRE(r.ok());
  checkCube(*r);
}

TEST_CASE("STL binary: a cube starting with 'solid' welds to 8 vertices", "[io][stl]") {
  const std::string bytes = binaryCube();
  REQUIRE(bytes.size() == 84 + 50 * 12);
  auto r = readFile("cube_binary.stl", bytes);
  REQUIRE(r.ok());
  checkCube(*r);
}

TEST_CASE("STL: -0 and +0 weld; several solids; upper-case keywords", "[io][stl]") {
  const std::string text =
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid "
      "a\n"
      "SOLID B\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX -0 0 0\nVERTEX 0 1 0\nVERTEX -1 0 "
      "0\nENDLOOP\nENDFACET\nENDSOLID B\n";
  auto r = readFile("two.stl", text);
  REQUIRE(r.ok());
  CHECK(r->vertexCount() == 4);
  CHECK(r->triangles == std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}});
}

TEST_CASE("STL error: a triangle count the file cannot hold", "[io][stl][errors]") {
  std::string bytes = binaryCube();
  bytes[80] = bytes[81] = bytes[82] = bytes[83] = char(0xff);
  bytes.resize(200);
  std::string header(80, 'x');  // not "solid": only binary is possible
  checkFileError("huge.stl", header + bytes.substr(80),
                 "byte 80: the header declares 4294967295 triangles (214748364834 bytes)");
  checkFileError("short.stl", binaryCube().substr(0, 84 + 50 * 11 + 7).replace(0, 5, "xxxxx"),
                 "byte 80: the header declares 12 triangles");
  // A truncated binary file whose header says "solid" is still read as binary.
  checkFileError("short_solid.stl", binaryCube().substr(0, 84 + 50 * 11 + 7),
                 "byte 80: the header declares 12 triangles");
  checkFileError("tiny.stl", "\x01\x02\x03", "byte 3: truncated binary STL header");
}

TEST_CASE("STL error: non-finite coordinates", "[io][stl][errors]") {
  checkFileError("nan.stl", binaryCube(std::numeric_limits<float>::quiet_NaN(), 3),
                 "byte " + std::to_string(84 + 3 * 50 + 12) + ": triangle 4 of 12 has a non-finite coordinate");
  checkFileError("inf.stl", binaryCube(std::numeric_limits<float>::infinity(), 11),
                 "triangle 12 of 12 has a non-finite coordinate");
  checkFileError("inf_ascii.stl", "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 inf 0\n",
                 "line 5: non-finite coordinate 'inf'");
}

TEST_CASE("STL error: malformed ASCII", "[io][stl][errors]") {
  const std::string start = "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\n";
  checkFileError("malformed.stl", start + "vertex 1 0 O\n", "line 5: malformed number 'O'");
  checkFileError("short_vertex.stl", start + "vertex 1 0\n", "line 5: a vertex needs 3 coordinates");
  checkFileError("two.stl", start + "vertex 1 0 0\nendloop\nendfacet\nendsolid\n",
                 "line 6: facet 1 has 2 vertices (at least 3 needed)");
  checkFileError("keyword.stl", start + "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacett\n",
                 "line 8: expected 'endfacet', found 'endfacett'");
  checkFileError("unfinished.stl", start + "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n",
                 "line 8: the file ends before 'endsolid'");
  checkFileError("cut.stl", start, "line 4: the file ends inside facet 1");
  checkFileError("empty.stl", "solid x\nendsolid x\n", "the file holds no faces");
  checkFileError("flat.stl",
                 "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 0\nvertex 1 0 "
                 "0\nendloop\nendfacet\nendsolid\n",
                 "all 1 faces are degenerate");
}
