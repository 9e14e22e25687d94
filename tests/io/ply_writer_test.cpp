#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<TriMesh> meshes() {
  return {icosahedron(), torus(16, 9), grid(7), cylinder(10, 3), shuffled(midpointSubdivide(icosahedron(), 2), 3)};
}

}  // namespace

TEST_CASE("PLY round trips: binary and ASCII, float and double", "[io][ply]") {
  for (int binary = 0; binary < 2; ++binary)
    for (int precise = 0; precise < 2; ++precise) {
      WriteOptions options;
      options.binary = binary;
      options.doublePrecision = precise;
      for (const TriMesh& mesh : meshes()) {
        INFO("binary " << binary << ", double " << precise);
        const std::string path = writeTempFile("round.ply", "");
        REQUIRE(writeMesh(path, mesh, options).ok());
        CHECK(slurp(path).find(binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n") == 4);
        auto r = readMesh(path);
        REQUIRE(r.ok());
        checkSameMesh(*r, precise ? mesh : roundedToFloat(mesh));  // exact in both cases
      }
    }
}

TEST_CASE("PLY with vertex and face colours: header and bytes", "[io][ply]") {
  TriMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)};
  mesh.triangles = {{0, 1, 2}, {2, 1, 3}};
  WriteOptions options;
  options.vertexColors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {1, 2, 3}};
  options.faceColors = {{10, 20, 30}, {40, 50, 60}};

  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment Patchwave\nelement vertex 4\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 2\nproperty list uchar int vertex_indices\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  const std::string path = writeTempFile("colours.ply", "");
  REQUIRE(writeMesh(path, mesh, options).ok());
  const std::string b = slurp(path);
  REQUIRE(b.size() == header.size() + 4 * 15 + 2 * 16);
  CHECK(b.substr(0, header.size()) == header);
  const size_t v3 = header.size() + 3 * 15;  // the last vertex
  float x;
  std::memcpy(&x, b.data() + v3, 4);
  CHECK(x == 1.0f);
  CHECK(b.substr(v3 + 12, 3) == std::string("\x01\x02\x03"));
  const size_t f1 = header.size() + 4 * 15 + 16;  // the second face
  CHECK(b.substr(f1, 13) == std::string("\x03\x02\0\0\0\x01\0\0\0\x03\0\0\0", 13));
  CHECK(b.substr(f1 + 13, 3) == std::string("\x28\x32\x3c"));
  auto r = readMesh(path);
  REQUIRE(r.ok());
  checkSameMesh(*r, mesh);

  options.binary = false;
  REQUIRE(writeMesh(path, mesh, options).ok());
  const std::string a = slurp(path);
  CHECK(a.find("format ascii 1.0\n") == 4);
  CHECK(a.find("end_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n1 1 0 1 2 3\n3 0 1 2 10 20 30\n3 2 1 3 40 50 "
               "60\n") != std::string::npos);
  r = readMesh(path);
  REQUIRE(r.ok());
  checkSameMesh(*r, mesh);
}

TEST_CASE("PLY writer refuses mismatched colours and bad meshes, leaving the old file", "[io][ply][errors]") {
  const std::string path = writeTempFile("keep.ply", "old contents");
  WriteOptions options;
  options.vertexColors.resize(3);
  Status s = writeMesh(path, icosahedron(), options);
  CHECK(s.code() == StatusCode::kInvalidArgument);
  CHECK(s.message() == path + ": 3 vertex colours for 12 vertices");

  options = {};
  options.faceColors.resize(21);
  CHECK(writeMesh(path, icosahedron(), options).message() == path + ": 21 face colours for 20 faces");

  TriMesh bad = icosahedron();
  bad.triangles[5][1] = 12;
  CHECK(writeMesh(path, bad).message() == path + ": face 6 of 20: vertex index 12 out of range (12 vertices)");
  bad = icosahedron();
  bad.positions[2].y() = std::nan("");
  CHECK(writeMesh(path, bad).message() == path + ": vertex 3 of 12 has a non-finite coordinate");
  bad.triangles.clear();
  CHECK(writeMesh(path, bad).message() == path + ": the mesh has no faces");
  CHECK(slurp(path) == "old contents");
}
