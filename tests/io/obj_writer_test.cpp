#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;

TEST_CASE("OBJ round trips are exact", "[io][obj]") {
  for (const TriMesh& mesh : {icosahedron(), torus(9, 7), grid(4), shuffled(uvSphere(5, 7), 1)}) {
    const std::string path = writeTempFile("round.obj", "");
    REQUIRE(writeMesh(path, mesh).ok());
    auto r = readMesh(path);
    REQUIRE(r.ok());
    checkSameMesh(*r, mesh);
  }
}

TEST_CASE("OBJ text, with the vertex colour extension", "[io][obj]") {
  TriMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 1e-20, -2)};
  mesh.triangles = {{0, 1, 2}};
  WriteOptions options;
  options.vertexColors = {{255, 0, 0}, {0, 51, 0}, {0, 0, 0}};
  const std::string path = writeTempFile("colours.obj", "");
  REQUIRE(writeMesh(path, mesh, options).ok());
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text == "# Patchwave\nv 0 0 0 1 0 0\nv 0.1 0 0 0 0.2 0\nv 0 1e-20 -2 0 0 0\nf 1 2 3\n");
  auto r = readMesh(path);
  REQUIRE(r.ok());
  checkSameMesh(*r, mesh);
}
