// Starting probabilities of the zerotree coder's models in ContextMode::kPrimed: trained
// on semi-regular meshes by tests/patch/train_priors.cpp (context_priors.cpp is its
// output). A primed model starts at its prior as if it had seen kPriorSeen bits, so it
// still adapts fast (range_coder.h's fresh-model shifts) where a mesh differs.
#pragma once

#include <array>
#include <cstdint>

#include "coding/coding.h"

namespace patchwave::zerotree_detail {

// 3 measured best of 0, 1, 3, 7 (horse rule 2, three steps): 7877 -> 7725 / 7724 / 7735
// bytes at 1/4096 of the diagonal for 1 / 3 / 7.
inline constexpr uint8_t kPriorSeen = 3;
// Probability of a 0 in 1/2^BitModel::kBits; BitModel::kHalf where untrained.
extern const std::array<uint16_t, kModelCount> kContextPriors;

}  // namespace patchwave::zerotree_detail
