// Stage 1a: how fine the full stream goes and how many bits the base takes, from the
// fidelity the full stream is to reach: within 0.5 dB of the remesh's own error (more
// would code the remesh, not the input), the input's float32 precision for a mesh that
// was not remeshed, or a PSNR the user names.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "encode/stages.h"

namespace patchwave::encode {
namespace {

// The quantisation error aimed at beside a remesh's: in quadrature it costs
// 10 log10(1 + 0.25^2) = 0.26 dB.
constexpr double kRemeshShare = 0.25;
// The coded error over the uniform-quantisation model below: measured 1.12 (a bumpy
// sphere asked for 90 dB got 89.0), 1.17 (remeshed horse and bunny), 1.02
// (bunny_sgim_sr7); the step is made this much finer.
constexpr double kModelExcess = 1.2;
// A PSNR target (--psnr) is met by a full stream this much above it.
constexpr double kTargetMarginDb = 1;
// The least base bits: below them Draco's base costs no less (README of encode.h).
constexpr int kLeastBaseBits = 12;

// "2^-17.3"
std::string powerOfTwo(double x) {
  char s[32];
  std::snprintf(s, sizeof s, "2^%.1f", std::log2(x));
  return s;
}

// The quantisation error aimed at (world units) and why.
// `floatRms`: the input's float32 rounding error (floatRoundingRms).
std::pair<double, std::string> targetRms(const EncodeOptions& o, const EncodeSource& source, double diagonal,
                                         double floatRms) {
  const bool remeshed = source.hasRemesh && source.remeshRms > 0;
  double total = 0;
  std::string why;
  if (o.fullPsnr > 0) {
    total = rmsOf(diagonal, o.fullPsnr);
    why = "the full stream at " + decibels(o.fullPsnr) + " (--full-psnr)";
  } else if (remeshed) {
    const double q = kRemeshShare * source.remeshRms;
    return {q, "the full stream within 0.5 dB of the remesh's " + decibels(psnrOf(diagonal, source.remeshRms))};
  } else {
    total = floatRms > 0 ? floatRms : rmsOf(diagonal, 150);
    why = "the input's float32 precision (" + decibels(psnrOf(diagonal, total)) + ")";
  }
  if (o.targetPsnr > 0 && psnrOf(diagonal, total) < o.targetPsnr + kTargetMarginDb) {
    total = rmsOf(diagonal, o.targetPsnr + kTargetMarginDb);
    why = "the PSNR target " + decibels(o.targetPsnr) + " and " + decibels(kTargetMarginDb) + " more";
  }
  if (!remeshed) return {total, why};
  // The remesh's error adds in quadrature; a target at or above the remesh's own PSNR
  // cannot be reached, and the finest useful step is the automatic one.
  const double least = kRemeshShare * source.remeshRms;
  const double room = total * total - source.remeshRms * source.remeshRms;
  if (room > least * least) return {std::sqrt(room), why};
  return {least, why + ", out of the remesh's reach (" + decibels(psnrOf(diagonal, source.remeshRms)) +
                     "): as close as it goes"};
}

}  // namespace

double floatRoundingRms(const std::vector<Vec3>& positions) {
  double sum = 0;
  for (const Vec3& p : positions)
    for (int c = 0; c < 3; ++c) {
      const float f = std::fabs(float(p[c]));
      const double ulp = double(std::nextafter(f, std::numeric_limits<float>::infinity())) - double(f);
      sum += ulp * ulp / 12;
    }
  return positions.empty() ? 0 : std::sqrt(sum / (3.0 * double(positions.size())));
}

Precision choosePrecision(const SemiRegularMesh& sr, const EncodeOptions& o, const EncodeSource& source) {
  const double srDiagonal = boundingBox(sr.positions).diagonal();
  Precision p;
  p.baseBits = o.basePositionBits > 0 ? o.basePositionBits : kLeastBaseBits;
  if (o.relativeStep > 0) {
    p.step = o.relativeStep * srDiagonal;
    p.why = "step " + powerOfTwo(o.relativeStep) + " of the diagonal (--step)";
    return p;
  }
  const double diagonal = source.reference ? boundingBox(source.reference->positions).diagonal() : srDiagonal;
  const double floatRms = floatRoundingRms(source.reference ? source.reference->positions : sr.positions);
  auto [q, why] = targetRms(o, source, diagonal, floatRms);
  // Nothing finer than the input's own float32 precision: a remesh that matches the input
  // (a box) would otherwise ask for steps and base bits far below it.
  if (q < floatRms) q = floatRms, why += ", held at the input's float32 precision";
  p.targetRms = q;
  // The full stream's error is the finest level's normal quantisation: uniform over its
  // step, 2^(levels-1) times the level-0 tangent step, 2^normalShift finer.
  p.step = q / kModelExcess * std::sqrt(12.0) * std::ldexp(1.0, o.normalShift - std::max(0, sr.levels - 1));
  if (o.basePositionBits <= 0 && sr.levels > 0) {
    // Base vertices keep Draco's error (no detail moves them); over the finest level they
    // carry about sqrt(base / all) of the surface's error. Half the target at most.
    const Box3 box = boundingBox(std::vector<Vec3>(sr.positions.begin(), sr.positions.begin() + sr.baseVertexCount));
    const Vec3 extent = box.max - box.min;
    const double range = std::max({extent.x(), extent.y(), extent.z()});
    const double share = std::sqrt(double(sr.baseVertexCount) / double(std::max<size_t>(1, sr.positions.size())));
    const double needed = std::ceil(std::log2(range * share * 2 / (std::sqrt(12.0) * q)));
    p.baseBits = std::clamp(int(needed), kLeastBaseBits, kMaxBasePositionBits);
  }
  p.why = "step " + powerOfTwo(p.step / srDiagonal) + " of the diagonal, base " + std::to_string(p.baseBits) +
          " bits: " + why;
  return p;
}

double leastStep(const Hierarchy& h, const std::vector<Vec3>& details, int normalShift) {
  // |detail / step| 2^(shift - level) stays below 2^28, half the coder's range (kMaxPlanes).
  double least = 0;
  const uint32_t v0 = h.vertexCount(0);
  for (int j = 0; j < h.levels(); ++j)
    for (uint32_t k = h.vertexCount(j) - v0; k < h.vertexCount(j + 1) - v0; ++k)
      for (int c = 0; c < 3; ++c)
        least =
            std::max(least, std::ldexp(std::fabs(details[k][c]), (c == 0 ? normalShift : 0) - j - (kMaxPlanes - 2)));
  return least;
}

}  // namespace patchwave::encode
