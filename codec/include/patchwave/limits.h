// Limits and sentinels every stage shares. The bundle format stores levels and normal
// shifts; readers refuse values beyond these.
#pragma once

#include <cstdint>

namespace patchwave {

// Subdivision levels of a hierarchy: 4^12 faces per base face already exceeds what any
// decoder holds (decode.h, kMaxDecodedFaces).
inline constexpr int kMaxLevels = 12;
// Extra precision of normal details over tangent ones, in bit-planes (EncodeOptions).
inline constexpr int kMaxNormalShift = 16;
// No vertex, edge, face, patch or stream.
inline constexpr uint32_t kNone = 0xffffffffu;

}  // namespace patchwave
