#include "coding/draco_base.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

namespace patchwave {

namespace {

// Draco's step of `bits`-bit positions over the extent of `positions`, or the float
// rounding of the coordinates on the way in and out if that is larger.
double quantisationStep(const std::vector<Vec3>& positions, int bits) {
  const Box3 box = boundingBox(positions);
  const double extent = std::max((box.max - box.min).maxCoeff(), 1e-30);
  const double largest = std::max(box.max.cwiseAbs().maxCoeff(), box.min.cwiseAbs().maxCoeff());
  return std::max(extent / double((1u << bits) - 1), 4.0 * largest * double(std::numeric_limits<float>::epsilon()));
}

// The input vertices in cells a few quantisation steps wide.
class VertexGrid {
 public:
  VertexGrid(const std::vector<Vec3>& positions, double step)
      : positions_(positions), origin_(boundingBox(positions).min), cell_(4.0 * step) {
    cells_.reserve(positions.size() * 2);
    for (uint32_t v = 0; v < positions.size(); ++v) cells_.emplace(hashOf(cellOf(positions[v])), v);
  }

  // Calls fn(v, squared distance) for every vertex in the cells around p (at least the
  // cell width from it).
  template <class Fn>
  void around(const Vec3& p, const Fn& fn) const {
    const auto c = cellOf(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto range = cells_.equal_range(hashOf({c[0] + dx, c[1] + dy, c[2] + dz}));
          for (auto it = range.first; it != range.second; ++it)
            fn(it->second, (positions_[it->second] - p).squaredNorm());
        }
  }

 private:
  std::array<int64_t, 3> cellOf(const Vec3& p) const {
    const Vec3 c = ((p - origin_) / cell_).array().floor();
    return {int64_t(c.x()), int64_t(c.y()), int64_t(c.z())};
  }
  static uint64_t hashOf(const std::array<int64_t, 3>& c) {
    return uint64_t(c[0]) * 73856093u ^ uint64_t(c[1]) * 19349663u ^ uint64_t(c[2]) * 83492791u;
  }

  const std::vector<Vec3>& positions_;
  Vec3 origin_;
  double cell_;
  std::unordered_multimap<uint64_t, uint32_t> cells_;
};

// Decoded vertex -> input vertex. Each decoded vertex lies within the quantisation error
// of its input vertex; where several input vertices lie that close (closer together than
// a step, or copies at one place), the faces decide.
class VertexMatcher {
 public:
  VertexMatcher(const TriMesh& base, const TriMesh& decoded, double step)
      : base_(base), decoded_(decoded), match_(decoded.positions.size(), kNone), taken_(base.positions.size(), 0) {
    const VertexGrid grid(base.positions, step);
    candidates_.resize(decoded.positions.size());
    for (uint32_t d = 0; d < decoded.positions.size(); ++d) {
      std::vector<std::pair<double, uint32_t>> near;
      grid.around(decoded.positions[d], [&](uint32_t v, double d2) { near.push_back({d2, v}); });
      std::sort(near.begin(), near.end());
      if (near.empty()) continue;
      const double reach = std::sqrt(near[0].first) + step;
      for (const auto& [d2, v] : near)
        if (d2 <= reach * reach) candidates_[d].push_back(v);
    }
    for (uint32_t d = 0; d < candidates_.size(); ++d)
      if (candidates_[d].size() == 1 && !taken_[candidates_[d][0]]) assign(d, candidates_[d][0]);
    facesOf_.resize(base.positions.size());
    for (uint32_t f = 0; f < base.triangles.size(); ++f)
      for (uint32_t v : base.triangles[f]) facesOf_[v].push_back(f);
  }

  // Spreads matches over faces; where nothing anchors a vertex, takes its first free
  // candidate and spreads again.
  Status run(std::vector<uint32_t>* out) {
    for (;;) {
      while (spread()) {}
      uint32_t open = kNone;
      for (uint32_t d = 0; d < match_.size() && open == kNone; ++d)
        if (match_[d] == kNone) open = d;
      if (open == kNone) break;
      for (uint32_t v : candidates_[open])
        if (!taken_[v]) {
          assign(open, v);
          break;
        }
      if (match_[open] == kNone)
        return InvalidArgument("base mesh: decoded vertex " + std::to_string(open) +
                               " matches no vertex of the input (Draco moved it more than a quantisation step)");
    }
    *out = std::move(match_);
    return Status::Ok();
  }

 private:
  void assign(uint32_t d, uint32_t v) {
    match_[d] = v;
    taken_[v] = 1;
  }

  // One pass over the decoded faces with a matched and an open corner: where a single
  // input face around the matched corner's vertex fits, its corners are the matches.
  bool spread() {
    bool progress = false;
    for (const Triangle& t : decoded_.triangles)
      for (int i = 0; i < 3; ++i) {
        if (match_[t[i]] == kNone || (match_[t[(i + 1) % 3]] != kNone && match_[t[(i + 2) % 3]] != kNone)) continue;
        uint32_t fit[2] = {kNone, kNone};
        int count = 0;
        for (uint32_t f : facesOf_[match_[t[i]]]) {
          const Triangle& g = base_.triangles[f];
          const int k = g[0] == match_[t[i]] ? 0 : g[1] == match_[t[i]] ? 1 : 2;
          const uint32_t u = g[(k + 1) % 3], w = g[(k + 2) % 3];
          if (fits(t[(i + 1) % 3], u) && fits(t[(i + 2) % 3], w) && (fit[0] != u || fit[1] != w))
            fit[0] = u, fit[1] = w, ++count;
        }
        if (count != 1) continue;
        for (int k = 1; k <= 2; ++k)
          if (match_[t[(i + k) % 3]] == kNone) assign(t[(i + k) % 3], fit[k - 1]);
        progress = true;
      }
    return progress;
  }

  // Whether decoded vertex d can be input vertex v.
  bool fits(uint32_t d, uint32_t v) const {
    if (match_[d] != kNone) return match_[d] == v;
    return !taken_[v] && std::find(candidates_[d].begin(), candidates_[d].end(), v) != candidates_[d].end();
  }

  const TriMesh& base_;
  const TriMesh& decoded_;
  std::vector<uint32_t> match_;
  std::vector<uint8_t> taken_;
  std::vector<std::vector<uint32_t>> candidates_;  // input vertices within reach
  std::vector<std::vector<uint32_t>> facesOf_;     // per input vertex
};

Status matchVertices(const TriMesh& base, const TriMesh& decoded, double step, std::vector<uint32_t>* out) {
  return VertexMatcher(base, decoded, step).run(out);
}

// Decoded vertices at the very place of another whose input vertex lies elsewhere.
size_t mergedVertices(const TriMesh& base, const EncodedBaseMesh& coded) {
  const auto& p = coded.decoded.positions;
  std::vector<uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return std::lexicographical_compare(p[a].data(), p[a].data() + 3, p[b].data(), p[b].data() + 3);
  });
  size_t merged = 0;
  for (size_t first = 0, i = 1; i < order.size(); ++i) {
    if (p[order[i]] != p[order[first]])
      first = i;
    else
      merged += base.positions[coded.originalVertex[order[i]]] != base.positions[coded.originalVertex[order[first]]];
  }
  return merged;
}

}  // namespace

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
  if (options.deduplicate) {
    if (!mesh.DeduplicateAttributeValues()) return InvalidArgument(what + ": Draco could not merge equal positions");
    mesh.DeduplicatePointIds();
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

  const double step = quantisationStep(base.positions, options.positionBits);
  PW_RETURN_IF_ERROR(matchVertices(base, out.decoded, step, &out.originalVertex));
  if (!sameFaces(out.decoded.triangles, out.originalVertex, base.triangles))
    return InvalidArgument("base mesh: Draco changed the connectivity");
  out.mergedVertices = mergedVertices(base, out);
  return out;
}

}  // namespace patchwave
