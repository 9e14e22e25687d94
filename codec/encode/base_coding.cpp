// Stage 1: the base mesh through Draco, and the semi-regular mesh renumbered onto the
// base as Draco decodes it (its order and its quantised positions).
#include <algorithm>
#include <string>

#include "coding/draco_base.h"
#include "core/edge_key.h"
#include "encode/stages.h"

namespace patchwave::encode {
namespace {

// The crease edges (pairs of the semi-regular mesh's base vertices) as edges of the coded
// base's hierarchy, whose vertices Draco renumbered.
std::vector<uint32_t> codedCreases(const Hierarchy& h, const std::vector<uint32_t>& originalVertex,
                                   const std::vector<std::array<uint32_t, 2>>& creaseEdges) {
  std::vector<uint32_t> out;
  if (creaseEdges.empty()) return out;
  std::vector<uint64_t> keys;
  for (const auto& c : creaseEdges) keys.push_back(edgeKey(c[0], c[1]));
  std::sort(keys.begin(), keys.end());
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    const Edge& edge = h.edge(0, e);
    if (std::binary_search(keys.begin(), keys.end(),
                           edgeKey(originalVertex[edge.vertex[0]], originalVertex[edge.vertex[1]])))
      out.push_back(e);
  }
  return out;
}

}  // namespace

StatusOr<CodedBase> codeBase(const SemiRegularMesh& sr, int positionBits, std::vector<std::string>* notes) {
  TriMesh base;
  base.positions.assign(sr.positions.begin(), sr.positions.begin() + sr.baseVertexCount);
  base.triangles = sr.baseFaces;
  auto encoded = encodeBaseMesh(base, {positionBits, 0});
  // Vertices that quantisation puts on one place although they lie apart leave faces of
  // no area in the decoded base, which no detail can mend (base vertices stay where
  // Draco puts them): more bits part them.
  int bits = positionBits;
  const size_t merged = encoded.ok() ? encoded->mergedVertices : 0;
  while (encoded.ok() && encoded->mergedVertices > 0 && bits < kMaxBasePositionBits)
    encoded = encodeBaseMesh(base, {++bits, 0});
  if (!encoded.ok()) return encoded.status();
  if (merged > 0) {
    std::string note =
        "base mesh: at " + std::to_string(positionBits) + " Draco position bits, " + std::to_string(merged) +
        " of its vertices would land on others closer than a step; coded with " + std::to_string(bits) + " bits";
    if (encoded->mergedVertices > 0) note += ", " + std::to_string(encoded->mergedVertices) + " still merged";
    notes->push_back(note);
  }
  auto coded = renumberOntoBase(sr, sr.baseVertexCount, encoded->decoded.triangles, encoded->originalVertex);
  if (!coded.ok()) return coded.status();
  std::vector<Vec3> positions = std::move(coded->positions);
  std::copy(encoded->decoded.positions.begin(), encoded->decoded.positions.end(), positions.begin());
  auto built = Hierarchy::build(sr.baseVertexCount, encoded->decoded.triangles, sr.levels);
  if (!built.ok()) return built.status();
  const std::vector<uint32_t> creases = codedCreases(*built, encoded->originalVertex, sr.creaseEdges);
  if (!creases.empty()) {
    std::vector<uint8_t> flags(built->edgeCount(0), 0);
    for (const uint32_t e : creases) flags[e] = 1;
    PW_RETURN_IF_ERROR(built->markCreases(flags));
  }
  return CodedBase{std::move(encoded->bytes), std::move(encoded->originalVertex), std::move(built).value(),
                   std::move(positions), creases};
}

}  // namespace patchwave::encode
