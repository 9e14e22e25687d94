#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;

namespace {

const std::string kLittleHeader =
    "ply\nformat binary_little_endian 1.0\nelement vertex 9\nproperty float x\nproperty float y\n"
    "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n";

// A 3 x 3 grid of vertices as four quads: faces are longer than the 3-index minimum, so
// a file cut inside the face list passes the header's count check.
std::string gridOfQuads(bool corrupt = false, int32_t badIndex = 0) {
  ByteBuilder b;
  b.text(kLittleHeader);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) b.put(float(x)).put(float(y)).put(0.0f);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      const int v = 3 * y + x;
      b.put(uint8_t(4))
          .put(int32_t(v))
          .put(int32_t(v + 1))
          .put(int32_t(v + 4))
          .put(int32_t(corrupt && v == 4 ? badIndex : v + 3));
    }
  return b.bytes();
}

}  // namespace

TEST_CASE("PLY binary little endian: quads are fan-triangulated", "[io][ply]") {
  auto r = readFile("quads.ply", gridOfQuads());
  REQUIRE(r.ok());
  CHECK(r->vertexCount() == 9);
  REQUIRE(r->faceCount() == 8);
  CHECK(r->triangles[0] == Triangle{0, 1, 4});
  CHECK(r->triangles[1] == Triangle{0, 4, 3});
  CHECK(r->positions[5] == Vec3(2, 1, 0));
}

TEST_CASE("PLY binary big endian: double coordinates, int list counts, extra properties and elements", "[io][ply]") {
  ByteBuilder b(/*bigEndian=*/true);
  b.text(
      "ply\nformat binary_big_endian 1.0\ncomment written by hand\nobj_info nothing\n"
      "element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty float confidence\n"
      "element extra 2\nproperty list ushort short values\nproperty uchar flag\n"
      "element face 2\nproperty uchar flags\nproperty list int int vertex_indices\nproperty float quality\n"
      "end_header\n");
  const double p[4][3] = {{0.1, 0.2, 0.3}, {1e-300, -2.5, 3}, {0, 1, 0}, {1, 1, 1.0 / 3}};
  for (auto& v : p) b.put(v[0]).put(v[1]).put(v[2]).put(0.5f);
  b.put(uint16_t(3)).put(int16_t(1)).put(int16_t(2)).put(int16_t(3)).put(uint8_t(7));
  b.put(uint16_t(0)).put(uint8_t(8));
  b.put(uint8_t(1)).put(int32_t(4)).put(int32_t(0)).put(int32_t(1)).put(int32_t(2)).put(int32_t(3)).put(0.25f);
  b.put(uint8_t(2)).put(int32_t(3)).put(int32_t(1)).put(int32_t(3)).put(int32_t(2)).put(0.75f);
  auto r = readFile("big.ply", b.bytes());
  REQUIRE(r.ok());
  REQUIRE(r->vertexCount() == 4);
  for (int i = 0; i < 4; ++i) CHECK(r->positions[i] == Vec3(p[i][0], p[i][1], p[i][2]));
  REQUIRE(r->faceCount() == 3);
  CHECK(r->triangles[0] == Triangle{0, 1, 2});
  CHECK(r->triangles[1] == Triangle{0, 2, 3});
  CHECK(r->triangles[2] == Triangle{1, 3, 2});
}

TEST_CASE("PLY ASCII: vertex_index, colour columns, CRLF lines, values across lines", "[io][ply]") {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment by hand\r\nelement vertex 4\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nproperty uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n"
      "element face 2\r\nproperty list uchar int vertex_index\r\nend_header\r\n"
      "0 0 0 255 0 0\r\n1 0 0 0 255 0\r\n1 1 0 0 0 255\r\n"
      "0 1 +1.5e0 9 9 9\r\n"
      "3 0 1 2\r\n4 0 2\r\n 3 1\r\n";
  auto r = readFile("ascii.ply", text);
  REQUIRE(r.ok());
  CHECK(r->vertexCount() == 4);
  CHECK(r->positions[3] == Vec3(0, 1, 1.5));
  REQUIRE(r->faceCount() == 3);
  CHECK(r->triangles[2] == Triangle{0, 3, 1});
}

TEST_CASE("PLY: every scalar type for coordinates, list counts and indices", "[io][ply]") {
  const char* types[] = {"char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
                         "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  auto put = [](ByteBuilder& b, int type, int value) {
    switch (type % 8) {
      case 0:
        b.put(int8_t(value));
        break;
      case 1:
        b.put(uint8_t(value));
        break;
      case 2:
        b.put(int16_t(value));
        break;
      case 3:
        b.put(uint16_t(value));
        break;
      case 4:
        b.put(int32_t(value));
        break;
      case 5:
        b.put(uint32_t(value));
        break;
      case 6:
        b.put(float(value));
        break;
      default:
        b.put(double(value));
        break;
    }
  };
  for (int big = 0; big < 2; ++big)
    for (int coord = 0; coord < 16; ++coord)
      for (int index = 0; index < 16; ++index) {
        if (index % 8 >= 6) continue;  // lists count and index in integers
        const int count = (coord + index) % 6;
        ByteBuilder b(big);
        b.text(std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
               " 1.0\nelement vertex 3\nproperty " + types[coord] + " x\nproperty " + types[coord] + " y\nproperty " +
               types[coord] + " z\nelement face 1\nproperty list " + types[count] + " " + types[index] +
               " vertex_indices\nend_header\n");
        for (int v = 0; v < 9; ++v) put(b, coord, v);
        put(b, count, 3);
        for (int v : {2, 1, 0}) put(b, index, v);
        INFO("coordinates " << types[coord] << ", count " << types[count] << ", index " << types[index] << ", big "
                            << big);
        auto r = readMeshFromMemory(b.bytes(), MeshFormat::kPly, "types.ply");
        REQUIRE(r.ok());
        CHECK(r->positions[2] == Vec3(6, 7, 8));
        CHECK(r->triangles == std::vector<Triangle>{{2, 1, 0}});
      }
}

TEST_CASE("PLY: degenerate faces are dropped", "[io][ply]") {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  auto r = readFile("degenerate.ply", head +
                                          "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                                          "0 0 0\n1 0 0\n0 1 0\n3 0 0 1\n3 0 1 2\n");
  REQUIRE(r.ok());
  CHECK(r->triangles == std::vector<Triangle>{{0, 1, 2}});
  checkFileError(
      "all_degenerate.ply",
      head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 1 1 2\n",
      "all 1 faces are degenerate");
}

TEST_CASE("PLY error: truncated binary file", "[io][ply][errors]") {
  const std::string full = gridOfQuads();
  const size_t body = kLittleHeader.size();
  // Cut 2 bytes into the third index of the last face (face 4 starts at body + 159).
  const std::string path = writeTempFile("truncated.ply", full.substr(0, body + 170));
  checkError(readMesh(path), path, "byte " + std::to_string(body + 168) + ": truncated face list (face 4 of 4)");

  // Every shorter prefix fails cleanly, with the file name first.
  for (size_t n = 0; n < full.size(); ++n) {
    INFO("cut at " << n);
    auto r = readMeshFromMemory(std::string_view(full).substr(0, n), MeshFormat::kPly, "cut.ply");
    REQUIRE_FALSE(r.ok());
    CHECK(r.status().code() == StatusCode::kFormatError);
    CHECK(r.status().message().rfind("cut.ply: ", 0) == 0);
  }
}

TEST_CASE("PLY error: face index out of range", "[io][ply][errors]") {
  const size_t body = kLittleHeader.size();
  // Face 4 starts at body + 108 + 3 * 17; its last index is 13 bytes further on.
  checkFileError(
      "range.ply", gridOfQuads(true, 9),
      "byte " + std::to_string(body + 108 + 51 + 13) + ": face 4 of 4: vertex index 9 out of range (9 vertices)");
  checkFileError("negative.ply", gridOfQuads(true, INT32_MIN), "vertex index -2147483648 out of range");

  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n";
  checkFileError("range_ascii.ply", ascii, "line 13: face 1 of 1: vertex index 3 out of range (3 vertices)");
}

TEST_CASE("PLY error: non-finite coordinates", "[io][ply][errors]") {
  ByteBuilder b;
  b.text(
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
  const size_t body = b.bytes().size();
  b.put(0.f)
      .put(0.f)
      .put(0.f)
      .put(1.f)
      .put(std::numeric_limits<float>::quiet_NaN())
      .put(0.f)
      .put(0.f)
      .put(1.f)
      .put(0.f);
  b.put(uint8_t(3)).put(0).put(1).put(2);
  checkFileError("nan.ply", b.bytes(),
                 "byte " + std::to_string(body + 16) + ": vertex 2 of 3 has a non-finite coordinate (nan)");

  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  checkFileError("inf.ply", head + "0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n",
                 "line 11: vertex 2 of 3 has a non-finite coordinate (inf)");
  checkFileError("huge.ply", head + "0 0 0\n1 0 1e999\n0 1 0\n3 0 1 2\n",
                 "line 11: expected double in vertex 2 of 3, found '1e999'");
}

TEST_CASE("PLY error: counts the file cannot hold are refused before allocating", "[io][ply][errors]") {
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  binary.resize(200, '\0');
  checkFileError("claims.ply", binary, "line 3: element 'vertex' declares 2147483648 entries");

  std::string faces =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nelement face 18446744073709551615\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  faces.resize(200, '\0');
  checkFileError("claims_faces.ply", faces, "line 7: element 'face' declares 18446744073709551615 entries");

  std::string other =
      "ply\nformat binary_little_endian 1.0\nelement junk 4000000000\nproperty double a\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  other.resize(300, '\0');
  checkFileError("claims_other.ply", other, "line 3: element 'junk' declares 4000000000 entries");

  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  checkFileError("claims_ascii.ply", ascii, "line 3: element 'vertex' declares 100 entries");

  checkFileError("count_overflow.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nend_header\n",
                 "line 3: bad element count");
}

TEST_CASE("PLY error: malformed numbers and short faces", "[io][ply][errors]") {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  checkFileError("malformed.ply", head + "0 0 0\n1 0 0\n0 1 0x1\n3 0 1 2\n",
                 "line 12: expected float in vertex 3 of 3, found '0x1'");
  checkFileError("malformed_index.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n",
                 "line 13: expected int in face 1 of 1, found '2.5'");
  checkFileError("count_range.ply", head + "0 0 0\n1 0 0\n0 1 0\n256 0 1 2\n",
                 "expected uchar in face 1 of 1, found '256'");
  checkFileError("two.ply", head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
                 "line 13: face 1 of 1 has 2 vertices (at least 3 needed)");
  checkFileError("ends.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "line 13: the file ends inside face 1 of 1");
}

TEST_CASE("PLY error: headers", "[io][ply][errors]") {
  const std::string v = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  checkFileError("magic.ply", "plx\nformat ascii 1.0\n", "line 1: not a PLY file");
  checkFileError("no_end.ply", "ply\nformat ascii 1.0\n" + v, "no 'end_header'");
  checkFileError("no_format.ply", "ply\n" + v + "end_header\n", "no 'format' line");
  checkFileError("format.ply", "ply\nformat binary_middle_endian 1.0\n", "line 2: unknown PLY format");
  checkFileError("keyword.ply", "ply\nformat ascii 1.0\nelemnt vertex 3\n", "line 3: unknown header keyword 'elemnt'");
  checkFileError("type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float128 x\n",
                 "line 4: unknown property type");
  checkFileError("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\n", "line 3: 'property' before any 'element'");
  checkFileError("float_count.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n",
                 "line 4: a list count must have an integer type");
  checkFileError("no_z.ply",
                 "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nelement face 0\n"
                 "property list uchar int vertex_indices\nend_header\n",
                 "line 3: element 'vertex' has no property 'z'");
  checkFileError(
      "float_index.ply",
      "ply\nformat ascii 1.0\n" + v + "element face 1\nproperty list uchar float vertex_indices\nend_header\n",
      "line 7: face indices must have an integer type");
}

TEST_CASE("PLY error: a mesh without faces (a point cloud)", "[io][ply][errors]") {
  const std::string v =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  checkFileError(
      "points.ply", v + "end_header\n0 0 0\n1 0 0\n0 1 0\n",
      "the file holds no faces (no 'face' element): a point cloud of 3 vertices, which Patchwave does not code");
  checkFileError("zero_faces.ply",
                 v + "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
                 "the file holds no faces: a point cloud of 3 vertices, which Patchwave does not code");
}
