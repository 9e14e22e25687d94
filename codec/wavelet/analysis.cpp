// Analysis (fine positions -> details), level by level: the detail of every odd vertex is
// its position minus the prediction synthesis makes (synthesis.cpp). Unlifted, so analysis
// has no order dependence. Native only (the encoder's).
#include "wavelet/transform.h"
#include "wavelet_internal.h"

namespace patchwave {

using wavelet_detail::frameFromStencil;
using wavelet_detail::predictFromStencil;

std::vector<Vec3> analyze(const Hierarchy& h, const std::vector<Vec3>& positions, const WaveletOptions& options) {
  const int levels = h.levels();
  if (positions.size() < h.vertexCount(levels)) return {};
  std::vector<Vec3> details(detailOffset(h, levels));
  PredictionScratch scratch;
  const Vec3* p = positions.data();
  UninitializedVector<OddStencil> stencils;
  for (int j = 0; j < levels; ++j) {
    Vec3* out = details.data() + detailOffset(h, j);
    h.levelStencils(j, &stencils);
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const OddStencil& s = stencils[e];
      const Vec3 d = p[h.oddVertex(j, e)] - predictFromStencil(h, j, s, p, options.filter, scratch, nullptr);
      out[e] = options.localFrame ? toFrame(frameFromStencil(s, p), d) : d;
    }
  }
  return details;
}

}  // namespace patchwave
