#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;
using Json = nlohmann::json;

namespace {

// The buffer: a unit square (4 float3), its ubyte indices, a triangle (3 float3), and
// ushort indices for the square.
std::string buffer(uint8_t lastIndex = 3, float poison = 0) {
  ByteBuilder b;
  for (float p : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, poison, 0.f, 1.f, 0.f}) b.put(p);
  for (uint8_t i : {0, 1, 2, 0, 2}) b.put(i);
  b.put(lastIndex).put(uint16_t(0));
  for (float p : {0.f, 0.f, 1.f, 1.f, 0.f, 1.f, 0.f, 1.f, 1.f}) b.put(p);
  for (uint16_t i : {0, 1, 2, 0, 2, 3}) b.put(i);
  return b.bytes();
}

// Mesh 0 (square, indexed by ubyte, plus a POINTS primitive) sits in node 0, moved by
// +10 in x; mesh 1 (triangle, not indexed) in its child node 1, mirrored in z. Mesh 2
// is in no node, so it is not drawn.
Json document(const std::string& bytes) {
  return Json{
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}, {"translation", {10, 0, 0}}, {"children", {1}}}, {{"mesh", 1}, {"scale", {1, 1, -1}}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}, {{"attributes", {{"POSITION", 0}}}, {"mode", 0}}}}},
        {{"primitives", {{{"attributes", {{"POSITION", 2}}}}}}},
        {{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 3}, {"mode", 4}}}}}}},
      {"buffers", {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 6}},
        {{"buffer", 0}, {"byteOffset", 56}, {"byteLength", 36}},
        {{"buffer", 0}, {"byteOffset", 92}, {"byteLength", 12}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5121}, {"count", 6}, {"type", "SCALAR"}},
        {{"bufferView", 2},
         {"componentType", 5126},
         {"count", 3},
         {"type", "VEC3"},
         {"min", {0, 0, 1}},
         {"max", {1, 1, 1}}},
        {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
  };
}

}  // namespace

TEST_CASE("glTF: embedded base64 buffer, node transforms, primitives of every kind", "[io][gltf]") {
  auto r = readFile("scene.gltf", document(buffer()).dump(1));
  REQUIRE(r.ok());
  REQUIRE(r->vertexCount() == 7);
  CHECK(r->positions[0] == Vec3(10, 0, 0));
  CHECK(r->positions[2] == Vec3(11, 1, 0));
  CHECK(r->positions[5] == Vec3(11, 0, -1));  // scaled, then moved by the parent
  // The mirrored triangle's winding is flipped back.
  CHECK(r->triangles == std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {4, 6, 5}});
}

TEST_CASE("glTF: without scenes every mesh is read once, untransformed; ushort indices", "[io][gltf]") {
  Json doc = document(buffer());
  doc.erase("scene");
  doc.erase("scenes");
  auto r = readMeshFromMemory(doc.dump(), MeshFormat::kGltf, "meshes.gltf");
  REQUIRE(r.ok());
  CHECK(r->vertexCount() == 4 + 3 + 4);
  CHECK(r->positions[0] == Vec3(0, 0, 0));
  CHECK(r->faceCount() == 2 + 1 + 2);
  CHECK(r->triangles[4] == Triangle{7, 9, 10});
}

TEST_CASE("glTF: a matrix transform and an external buffer beside the file", "[io][gltf]") {
  const std::string bytes = buffer();
  Json doc = document(bytes);
  doc["nodes"][0].erase("translation");
  doc["nodes"][0]["matrix"] = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1};  // scale 2, then move (1, 2, 3)
  doc["buffers"][0]["uri"] = "scene_external.bin";
  writeTempFile("scene_external.bin", bytes);
  auto r = readFile("scene_external.gltf", doc.dump());
  REQUIRE(r.ok());
  CHECK(r->positions[2] == Vec3(3, 4, 3));

  // Held in memory, the file has no folder to resolve the buffer against.
  auto m = readMeshFromMemory(doc.dump(), MeshFormat::kGltf, "memory.gltf");
  REQUIRE_FALSE(m.ok());
  CHECK(m.status().message().rfind("memory.gltf: refers to an external file (", 0) == 0);
}

TEST_CASE("glTF error: not valid glTF", "[io][gltf][errors]") {
  checkFileError("broken.gltf", "{ \"asset\": { \"version\": \"2.0\" ", "invalid glTF");
  checkFileError("array.gltf", "[1, 2, 3]", "invalid glTF");
  Json noVersion = document(buffer());
  noVersion.erase("asset");
  checkFileError("no_asset.gltf", noVersion.dump(), "invalid glTF");
}

TEST_CASE("glTF error: accessors that leave their buffer, bad indices, no faces", "[io][gltf][errors]") {
  Json doc = document(buffer());
  doc["accessors"][0]["count"] = 5;
  checkFileError("count.gltf", doc.dump(),
                 "mesh 0 primitive 0 POSITION: accessor 0: 5 elements do not fit in buffer view 0");

  doc = document(buffer());
  doc["accessors"][1]["count"] = uint64_t(1) << 62;
  checkFileError("huge_count.gltf", doc.dump(), "elements do not fit in buffer view 1");

  doc = document(buffer());
  doc["bufferViews"][2]["byteLength"] = 1000;
  checkFileError("view.gltf", doc.dump(), "buffer view 2 extends past its buffer");

  checkFileError("range.gltf", document(buffer(4)).dump(), "mesh 0 primitive 0: index 4 out of range (4 vertices)");

  doc = document(buffer());
  doc["accessors"][1]["count"] = 5;
  checkFileError("partial.gltf", doc.dump(), "5 indices do not make whole triangles");

  checkFileError("nan.gltf", document(buffer(3, std::numeric_limits<float>::quiet_NaN())).dump(),
                 "mesh 0 primitive 0: vertex 3 of 4 has a non-finite coordinate");

  doc = document(buffer());
  doc["meshes"][0]["primitives"][0]["attributes"].erase("POSITION");
  checkFileError("position.gltf", doc.dump(), "mesh 0 primitive 0 has no POSITION");

  doc = document(buffer());
  doc["nodes"][1]["children"] = {0};
  checkFileError("cycle.gltf", doc.dump(), "node 0 is reached twice");

  doc = document(buffer());
  doc["meshes"][0]["primitives"].erase(0);
  doc["meshes"][1]["primitives"][0]["mode"] = 1;
  checkFileError("points.gltf", doc.dump(), "the file holds no faces");
}

TEST_CASE("GLB error: container problems have byte offsets", "[io][gltf][errors]") {
  const std::string path = writeTempFile("source.glb", "");
  REQUIRE(writeMesh(path, icosahedron()).ok());
  REQUIRE(readMesh(path).ok());
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  checkFileError("cut.glb", bytes.substr(0, bytes.size() - 10),
                 "byte 8: the header declares " + std::to_string(bytes.size()) + " bytes");
  checkFileError("header.glb", bytes.substr(0, 15), "byte 15: truncated GLB header");
  std::string v1 = bytes;
  v1[4] = 1;
  checkFileError("version.glb", v1, "byte 4: GLB version 1 is not supported");
  std::string json = bytes;
  json[12] = json[13] = json[14] = char(0xff);
  checkFileError("json.glb", json, "byte 12: JSON chunk of");
  std::string bin = bytes;
  const uint32_t jsonLength = uint8_t(bytes[12]) | uint8_t(bytes[13]) << 8 | uint8_t(bytes[14]) << 16;
  bin[20 + jsonLength + 2] = char(0x7f);
  checkFileError("bin.glb", bin, "byte " + std::to_string(20 + jsonLength) + ": binary chunk of");
}
