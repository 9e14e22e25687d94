// Stage 1: the base mesh through Draco, and the semi-regular mesh renumbered onto the
// base as Draco decodes it (its order and its quantised positions).
#include <algorithm>

#include "coding/draco_base.h"
#include "encode/stages.h"

namespace patchwave::encode {

StatusOr<CodedBase> codeBase(const SemiRegularMesh& sr, int positionBits) {
  TriMesh base;
  base.positions.assign(sr.positions.begin(), sr.positions.begin() + sr.baseVertexCount);
  base.triangles = sr.baseFaces;
  auto encoded = encodeBaseMesh(base, {positionBits, 0});
  if (!encoded.ok()) return encoded.status();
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
