// Synthesis (details -> positions), level by level. Unlifted, so synthesis of level j+1
// needs level j only: the decoder can stop, or resume, at any level.
#include <algorithm>

#include "wavelet/transform.h"
#include "wavelet_internal.h"

namespace patchwave {

using wavelet_detail::frameFromStencil;
using wavelet_detail::predictFromStencil;

void synthesizeLevel(const Hierarchy& h, int level, const Vec3* details, const WaveletOptions& options,
                     std::vector<Vec3>* positions, PredictionScratch* scratch) {
  if (level < 0 || level >= h.levels() || positions->size() < h.vertexCount(level)) return;
  if (positions->size() < h.vertexCount(level + 1)) positions->resize(h.vertexCount(level + 1));
  PredictionScratch local;
  PredictionScratch& work = scratch ? *scratch : local;
  Vec3* p = positions->data();
  UninitializedVector<OddStencil> stencils;
  h.levelStencils(level, &stencils);
  for (uint32_t e = 0; e < h.edgeCount(level); ++e) {
    const OddStencil& s = stencils[e];
    const Vec3 predicted = predictFromStencil(h, level, s, p, options.filter, work, nullptr);
    if (!details) {
      p[h.oddVertex(level, e)] = predicted;
      continue;
    }
    const Vec3 d = options.localFrame ? fromFrame(frameFromStencil(s, p), details[e]) : details[e];
    p[h.oddVertex(level, e)] = predicted + d;
  }
}

std::vector<Vec3> synthesize(const Hierarchy& h, const std::vector<Vec3>& basePositions,
                             const std::vector<Vec3>& details, const WaveletOptions& options, int depth) {
  if (depth < 0 || depth > h.levels()) depth = h.levels();
  std::vector<Vec3> positions(basePositions.begin(),
                              basePositions.begin() + std::min<size_t>(basePositions.size(), h.vertexCount(0)));
  positions.resize(h.vertexCount(0), Vec3::Zero());
  positions.reserve(h.vertexCount(depth));
  PredictionScratch scratch;
  for (int j = 0; j < depth; ++j) {
    const size_t offset = detailOffset(h, j);
    const Vec3* block = offset + h.edgeCount(j) <= details.size() ? details.data() + offset : nullptr;
    synthesizeLevel(h, j, block, options, &positions, &scratch);
  }
  return positions;
}

}  // namespace patchwave
