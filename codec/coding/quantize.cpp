#include <cmath>
#include <string>

#include "coding/coding.h"

namespace patchwave {

namespace {

Status checkInput(size_t details, uint32_t count, const QuantizerParams& params) {
  if (details != count)
    return InvalidArgument("quantize: " + std::to_string(details) + " details for " + std::to_string(count) +
                           " coefficients");
  if (!(params.step > 0) || !std::isfinite(params.step))
    return InvalidArgument("quantize: the step must be positive and finite");
  if (params.normalShift < 0 || params.normalShift > kMaxNormalShift)
    return InvalidArgument("quantize: normalShift must be in 0.." + std::to_string(kMaxNormalShift));
  return Status::Ok();
}

}  // namespace

StatusOr<QuantizedDetails> quantize(const Hierarchy& h, const std::vector<Vec3>& details,
                                    const QuantizerParams& params) {
  const uint32_t count = coefficientCount(h);
  PW_RETURN_IF_ERROR(checkInput(details.size(), count, params));

  QuantizedDetails out;
  out.params = params;
  for (int c = 0; c < 3; ++c) {
    out.q[c].resize(count);
    out.scaled[c].resize(count);
  }
  const double limit = std::ldexp(1.0, kMaxPlanes - 1);
  const uint32_t v0 = h.vertexCount(0);
  for (int j = 0; j < h.levels(); ++j) {
    const uint32_t begin = h.vertexCount(j) - v0, end = h.vertexCount(j + 1) - v0;
    for (int c = 0; c < 3; ++c) {
      // w_j s_c / step as a power-of-two shift of 1/step: exact scaling.
      const int shift = (c == 0 ? params.normalShift : 0) - j;
      for (uint32_t k = begin; k < end; ++k) {
        const double x = std::ldexp(details[k][c] / params.step, shift);
        if (!std::isfinite(x)) return InvalidArgument("quantize: detail " + std::to_string(k) + " is not finite");
        if (std::fabs(x) >= limit)
          return InvalidArgument("quantize: detail " + std::to_string(k) +
                                 " needs more than 2^29 steps (step too small)");
        out.scaled[c][k] = x;
        out.q[c][k] = int32_t(std::trunc(x));
      }
    }
  }
  return out;
}

StatusOr<QuantizedDetails> quantizeTree(const CoefficientTree& tree, const std::vector<Vec3>& details,
                                        const QuantizerParams& params) {
  PW_RETURN_IF_ERROR(checkInput(details.size(), tree.coefficientCount, params));
  QuantizedDetails out;
  out.params = params;
  const double limit = std::ldexp(1.0, kMaxPlanes - 1);
  for (int c = 0; c < 3; ++c) {
    out.q[c].resize(tree.size());
    out.scaled[c].resize(tree.size());
    for (uint32_t i = 0; i < tree.size(); ++i) {
      const uint32_t k = tree.coefficient[i];
      const int shift = (c == 0 ? params.normalShift : 0) - tree.level[i];
      const double x = std::ldexp(details[k][c] / params.step, shift);
      if (!std::isfinite(x)) return InvalidArgument("quantize: detail " + std::to_string(k) + " is not finite");
      if (std::fabs(x) >= limit)
        return InvalidArgument("quantize: detail " + std::to_string(k) +
                               " needs more than 2^29 steps (step too small)");
      out.scaled[c][i] = x;
      out.q[c][i] = int32_t(std::trunc(x));
    }
  }
  return out;
}

}  // namespace patchwave
