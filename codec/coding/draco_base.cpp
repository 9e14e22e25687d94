#include "coding/draco_base.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

namespace patchwave {

StatusOr<TriMesh> decodeDracoMesh(const uint8_t* data, size_t size, const std::string& what) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) return FormatError(what + ": Draco: " + decoded.status().error_msg_string());
  const draco::Mesh& mesh = *decoded.value();
  const draco::PointAttribute* position = mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!position || position->num_components() != 3) return FormatError(what + ": no 3-component positions");
  TriMesh out;
  out.positions.resize(mesh.num_points());
  for (draco::PointIndex p(0); p < mesh.num_points(); ++p) {
    float xyz[3];
    if (!position->ConvertValue<float, 3>(position->mapped_index(p), xyz))
      return FormatError(what + ": unreadable position");
    out.positions[p.value()] = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  out.triangles.resize(mesh.num_faces());
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    const auto& face = mesh.face(f);
    out.triangles[f.value()] = {face[0].value(), face[1].value(), face[2].value()};
  }
  return out;
}

StatusOr<TriMesh> decodeBaseMesh(const uint8_t* data, size_t size) { return decodeDracoMesh(data, size, "base mesh"); }

StatusOr<std::vector<uint8_t>> encodeDracoMesh(const TriMesh& input, const BaseMeshOptions& options,
                                               const std::string& what) {
  if (options.positionBits < 8 || options.positionBits > 30)
    return InvalidArgument(what + ": position bits must be in 8..30");
  const uint32_t V = uint32_t(input.positions.size());
  draco::Mesh mesh;
  mesh.set_num_points(V);
  draco::GeometryAttribute attribute;
  attribute.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
  const int id = mesh.AddAttribute(attribute, true, V);
  for (uint32_t v = 0; v < V; ++v) {
    const Vec3& p = input.positions[v];
    const float xyz[3] = {float(p.x()), float(p.y()), float(p.z())};
    mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(v), xyz);
  }
  for (const Triangle& t : input.triangles) {
    draco::Mesh::Face face;
    for (int k = 0; k < 3; ++k) face[k] = draco::PointIndex(t[k]);
    mesh.AddFace(face);
  }
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, options.positionBits);
  encoder.SetSpeedOptions(options.speed, options.speed);
  encoder.SetEncodingMethod(options.sequential ? draco::MESH_SEQUENTIAL_ENCODING : draco::MESH_EDGEBREAKER_ENCODING);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok()) return InvalidArgument(what + ": Draco: " + status.error_msg_string());
  return std::vector<uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

StatusOr<EncodedBaseMesh> encodeBaseMesh(const TriMesh& base, const BaseMeshOptions& options) {
  const uint32_t V = uint32_t(base.positions.size());
  auto bytes = encodeDracoMesh(base, options, "base mesh");
  if (!bytes.ok()) return bytes.status();
  EncodedBaseMesh out;
  out.bytes = std::move(bytes).value();
  auto decoded = decodeBaseMesh(out.bytes.data(), out.bytes.size());
  if (!decoded.ok()) return decoded.status();
  out.decoded = std::move(decoded).value();
  if (out.decoded.positions.size() != V || out.decoded.triangles.size() != base.triangles.size())
    return InvalidArgument("base mesh: Draco returned " + std::to_string(out.decoded.positions.size()) +
                           " vertices and " + std::to_string(out.decoded.triangles.size()) + " faces for " +
                           std::to_string(V) + " and " + std::to_string(base.triangles.size()));

  // Match each decoded vertex to the nearest input vertex through a grid of cells a few
  // quantisation steps wide, then prove the match by comparing face sets.
  const Box3 box = boundingBox(base.positions);
  const double extent = std::max((box.max - box.min).maxCoeff(), 1e-30);
  const double cell = 4.0 * extent / double((1u << options.positionBits) - 1);
  auto cellOf = [&](const Vec3& p) {
    const Vec3 c = ((p - box.min) / cell).array().floor();
    return std::array<int64_t, 3>{int64_t(c.x()), int64_t(c.y()), int64_t(c.z())};
  };
  auto hashOf = [](const std::array<int64_t, 3>& c) {
    return uint64_t(c[0]) * 73856093u ^ uint64_t(c[1]) * 19349663u ^ uint64_t(c[2]) * 83492791u;
  };
  std::unordered_multimap<uint64_t, uint32_t> grid;
  grid.reserve(V * 2);
  for (uint32_t v = 0; v < V; ++v) grid.emplace(hashOf(cellOf(base.positions[v])), v);
  out.originalVertex.assign(V, kNone);
  std::vector<uint8_t> taken(V, 0);
  for (uint32_t d = 0; d < V; ++d) {
    const Vec3& p = out.decoded.positions[d];
    const auto c = cellOf(p);
    double best = std::numeric_limits<double>::infinity();
    uint32_t bestVertex = kNone;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto range = grid.equal_range(hashOf({c[0] + dx, c[1] + dy, c[2] + dz}));
          for (auto it = range.first; it != range.second; ++it) {
            const double dist = (base.positions[it->second] - p).squaredNorm();
            if (dist < best) best = dist, bestVertex = it->second;
          }
        }
    if (bestVertex == kNone || taken[bestVertex])
      return InvalidArgument("base mesh: vertices closer than the Draco quantisation step (" +
                             std::to_string(options.positionBits) + " bits); use more bits");
    taken[bestVertex] = 1;
    out.originalVertex[d] = bestVertex;
  }
  if (!sameFaces(out.decoded.triangles, out.originalVertex, base.triangles))
    return InvalidArgument("base mesh: Draco changed the connectivity");
  return out;
}

}  // namespace patchwave
