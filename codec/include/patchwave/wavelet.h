// Wavelets as a library user chooses and measures them: the prediction filter of a
// patch's stream, and how much of the detail energy lies along the normal (what makes a
// remesh cheap to code). The transform itself is internal (codec/wavelet/transform.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace patchwave {

enum class WaveletFilter : uint8_t {
  kButterfly = 0,  // modified Butterfly inside, four-point rule along boundaries
  kLinear = 1,     // midpoint of the edge
};

// Energy of details split by frame component: sums of squares of the normal, tangent and
// bitangent components.
struct DetailEnergy {
  size_t count = 0;
  double normal = 0, tangent = 0, bitangent = 0;

  double total() const { return normal + tangent + bitangent; }
  // E_n / (E_n + E_t), E_t = tangent + bitangent energy; 0 when all details are zero.
  double normalShare() const { return total() > 0 ? normal / total() : 0.0; }
  double rmsNormal() const;
  double rmsTangent() const;
  double rmsBitangent() const;
  double rms() const;  // of the detail vectors' lengths
};

struct DetailStatistics {
  std::vector<DetailEnergy> levels;  // one per level of details, coarsest first
  DetailEnergy overall;
};

}  // namespace patchwave
