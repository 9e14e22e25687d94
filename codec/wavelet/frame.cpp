// Local frames of odd vertices, from the coarser level's positions, which the decoder
// has before it needs the frame (the rules are inline, in wavelet_internal.h).
#include "wavelet/transform.h"
#include "wavelet_internal.h"

namespace patchwave {

Frame localFrame(const Hierarchy& h, int level, uint32_t edge, const Vec3* positions) {
  return wavelet_detail::frameFromStencil(h.stencil(level, edge), positions);
}

}  // namespace patchwave
