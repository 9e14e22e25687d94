// Stage 1: the base mesh through Draco, and the semi-regular mesh renumbered onto the
// base as Draco decodes it (its order and its quantised positions).
#include <algorithm>
#include <string>

#include "coding/draco_base.h"
#include "encode/stages.h"

namespace patchwave::encode {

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
  return CodedBase{std::move(encoded->bytes), std::move(encoded->originalVertex), std::move(built).value(),
                   std::move(positions)};
}

}  // namespace patchwave::encode
