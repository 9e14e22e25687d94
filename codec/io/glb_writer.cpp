// GLB writer: one mesh with one TRIANGLES primitive; float32 positions, uint32 indices
// and, when given, COLOR_0 as normalized uchar RGB. The JSON is built here directly.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "io/formats.h"
#include "io/writer_util.h"

namespace patchwave::io {
namespace {

constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

}  // namespace

StatusOr<std::string> encodeGlb(const TriMesh& mesh, const WriteOptions& options) {
  const uint64_t n = mesh.vertexCount(), m = mesh.faceCount();
  const bool colors = !options.vertexColors.empty();
  // Each colour takes 4 bytes: a vertex attribute's elements must start 4-byte aligned.
  const uint64_t positionBytes = n * 12, indexBytes = m * 12, colorBytes = colors ? n * 4 : 0;
  const uint64_t binBytes = positionBytes + indexBytes + colorBytes;
  // A GLB states its length in 32 bits; leave room for the JSON chunk, too.
  if (binBytes > (uint64_t(1) << 32) - (uint64_t(1) << 20))
    return Unsupported("the mesh is too large for GLB (4 GiB at most)");

  std::string bin;
  bin.reserve(size_t(binBytes));
  float lo[3], hi[3];
  std::fill(lo, lo + 3, std::numeric_limits<float>::infinity());
  std::fill(hi, hi + 3, -std::numeric_limits<float>::infinity());
  for (const Vec3& p : mesh.positions)
    for (int a = 0; a < 3; ++a) {
      const float c = float(p[a]);
      lo[a] = std::min(lo[a], c);
      hi[a] = std::max(hi[a], c);
      appendLittleEndian(bin, c);
    }
  uint32_t minIndex = UINT32_MAX, maxIndex = 0;
  for (const Triangle& t : mesh.triangles)
    for (uint32_t v : t) {
      minIndex = std::min(minIndex, v);
      maxIndex = std::max(maxIndex, v);
      appendLittleEndian(bin, v);
    }
  if (colors)
    for (const Rgb& c : options.vertexColors) {
      bin.append(reinterpret_cast<const char*>(c.data()), 3);
      bin += '\0';
    }

  using Json = nlohmann::ordered_json;
  Json attributes = {{"POSITION", 0}};
  if (colors) attributes["COLOR_0"] = 2;
  Json bufferViews = Json::array({
      {{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positionBytes}, {"target", kArrayBuffer}},
      {{"buffer", 0}, {"byteOffset", positionBytes}, {"byteLength", indexBytes}, {"target", kElementArrayBuffer}},
  });
  Json accessors = Json::array({
      {{"bufferView", 0},
       {"componentType", 5126},
       {"count", n},
       {"type", "VEC3"},
       {"min", {lo[0], lo[1], lo[2]}},
       {"max", {hi[0], hi[1], hi[2]}}},
      {{"bufferView", 1},
       {"componentType", 5125},
       {"count", 3 * m},
       {"type", "SCALAR"},
       {"min", {minIndex}},
       {"max", {maxIndex}}},
  });
  if (colors) {
    bufferViews.push_back({{"buffer", 0},
                           {"byteOffset", positionBytes + indexBytes},
                           {"byteLength", colorBytes},
                           {"byteStride", 4},
                           {"target", kArrayBuffer}});
    accessors.push_back(
        {{"bufferView", 2}, {"componentType", 5121}, {"normalized", true}, {"count", n}, {"type", "VEC3"}});
  }
  const Json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "Patchwave"}}},
      {"scene", 0},
      {"scenes", Json::array({{{"nodes", {0}}}})},
      {"nodes", Json::array({{{"mesh", 0}}})},
      {"meshes",
       Json::array({{{"primitives", Json::array({{{"attributes", attributes}, {"indices", 1}, {"mode", 4}}})}}})},
      {"buffers", Json::array({{{"byteLength", binBytes}}})},
      {"bufferViews", bufferViews},
      {"accessors", accessors},
  };
  std::string json = gltf.dump();
  json.append((4 - json.size() % 4) % 4, ' ');  // chunks are padded to 4 bytes

  std::string out;
  const uint64_t total = 12 + 8 + json.size() + 8 + bin.size();
  out.reserve(size_t(total));
  out += "glTF";
  appendLittleEndian(out, uint32_t(2));
  appendLittleEndian(out, uint32_t(total));
  appendLittleEndian(out, uint32_t(json.size()));
  appendLittleEndian(out, kChunkJson);
  out += json;
  appendLittleEndian(out, uint32_t(bin.size()));
  appendLittleEndian(out, kChunkBin);
  out += bin;
  return out;
}

}  // namespace patchwave::io
