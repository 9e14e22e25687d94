#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;
using Json = nlohmann::json;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

uint32_t u32(const std::string& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

}  // namespace

TEST_CASE("GLB round trip of generated meshes", "[io][glb]") {
  for (const TriMesh& mesh : {icosahedron(), torus(12, 8), grid(5), shuffled(uvSphere(6, 9), 7)}) {
    const std::string path = writeTempFile("round.glb", "");
    REQUIRE(writeMesh(path, mesh).ok());
    auto r = readMesh(path);
    REQUIRE(r.ok());
    checkSameMesh(*r, roundedToFloat(mesh));
  }
}

TEST_CASE("GLB structure: header, aligned chunks, accessors with min and max, colours", "[io][glb]") {
  const TriMesh mesh = torus(6, 4);
  WriteOptions options;
  for (size_t i = 0; i < mesh.vertexCount(); ++i) options.vertexColors.push_back({uint8_t(i), 128, uint8_t(255 - i)});
  const std::string path = writeTempFile("structure.glb", "");
  REQUIRE(writeMesh(path, mesh, options).ok());
  const std::string b = slurp(path);

  REQUIRE(b.size() >= 28);
  CHECK(b.substr(0, 4) == "glTF");
  CHECK(u32(b, 4) == 2);
  CHECK(u32(b, 8) == b.size());
  const uint32_t jsonLength = u32(b, 12);
  CHECK(u32(b, 16) == 0x4E4F534Au);
  CHECK(jsonLength % 4 == 0);
  const Json doc = Json::parse(b.substr(20, jsonLength));
  const size_t binAt = 20 + jsonLength;
  const uint32_t binLength = u32(b, binAt);
  CHECK(u32(b, binAt + 4) == 0x004E4942u);
  CHECK(binLength % 4 == 0);
  CHECK(binAt + 8 + binLength == b.size());

  CHECK(doc["asset"]["version"] == "2.0");
  CHECK(doc["buffers"][0]["byteLength"] == binLength);
  const Json& primitive = doc["meshes"][0]["primitives"][0];
  CHECK(primitive["mode"] == 4);
  const Json& position = doc["accessors"][primitive["attributes"]["POSITION"].get<int>()];
  CHECK(position["componentType"] == 5126);
  CHECK(position["type"] == "VEC3");
  CHECK(position["count"] == mesh.vertexCount());
  const Box3 box = boundingBox(roundedToFloat(mesh).positions);
  for (int a = 0; a < 3; ++a) {
    CHECK(position["min"][a].get<double>() == box.min[a]);
    CHECK(position["max"][a].get<double>() == box.max[a]);
  }
  const Json& indices = doc["accessors"][primitive["indices"].get<int>()];
  CHECK(indices["componentType"] == 5125);
  CHECK(indices["count"] == 3 * mesh.faceCount());
  CHECK(indices["min"][0] == 0);
  CHECK(indices["max"][0] == mesh.vertexCount() - 1);

  const Json& color = doc["accessors"][primitive["attributes"]["COLOR_0"].get<int>()];
  CHECK(color["componentType"] == 5121);
  CHECK(color["normalized"] == true);
  CHECK(color["type"] == "VEC3");
  const Json& colorView = doc["bufferViews"][color["bufferView"].get<int>()];
  CHECK(colorView["byteStride"] == 4);
  const size_t colorAt = binAt + 8 + colorView["byteOffset"].get<size_t>();
  CHECK(colorView["byteOffset"].get<size_t>() % 4 == 0);
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    CHECK(uint8_t(b[colorAt + 4 * i]) == options.vertexColors[i][0]);
    CHECK(uint8_t(b[colorAt + 4 * i + 1]) == 128);
    CHECK(uint8_t(b[colorAt + 4 * i + 2]) == options.vertexColors[i][2]);
  }
  // The file reads back, colours and all.
  auto r = readMesh(path);
  REQUIRE(r.ok());
  checkSameMesh(*r, roundedToFloat(mesh));
}

TEST_CASE("GLB writer refuses face colours", "[io][glb][errors]") {
  WriteOptions options;
  options.faceColors.assign(icosahedron().faceCount(), Rgb{1, 2, 3});
  const std::string path = writeTempFile("face_colours.glb", "old");
  const Status s = writeMesh(path, icosahedron(), options);
  CHECK(s.code() == StatusCode::kInvalidArgument);
  CHECK(s.message().find("face colours can only be written to PLY") != std::string::npos);
  CHECK(slurp(path) == "old");
}
