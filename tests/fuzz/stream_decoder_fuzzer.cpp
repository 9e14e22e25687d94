// The zerotree stream decoder on arbitrary bytes, fed in pieces whose sizes the first
// bytes choose: never a crash, bounded memory, and the same result whatever the pieces.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "coding/coding.h"
#include "hierarchy/hierarchy.h"
#include "patch/patches.h"
#include "support/test_meshes.h"

namespace {

const patchwave::Hierarchy& hierarchy() {
  static const patchwave::Hierarchy h = [] {
    const patchwave::TriMesh ico = patchwave::test::icosahedron();
    return std::move(patchwave::Hierarchy::build(12, ico.triangles, 3)).value();
  }();
  return h;
}

// The trees of one stream of a two-patch layout: 0 the first patch's, 1 their seam's
// (a binary tree), or the whole hierarchy's.
const patchwave::CoefficientTree& treeOf(int which) {
  static const std::array<patchwave::CoefficientTree, 3> trees = [] {
    std::vector<uint32_t> partition(20, 0);
    for (uint32_t f = 0; f < 7; ++f) partition[f] = 1;
    const auto layout = std::move(patchwave::PatchLayout::build(hierarchy(), partition, 2)).value();
    std::array<patchwave::CoefficientTree, 3> out;
    out[0] = std::move(layout.tree(hierarchy(), 0)).value();
    out[1] = std::move(layout.tree(hierarchy(), 2)).value();
    out[2] = std::move(patchwave::buildCoefficientTree(hierarchy(), patchwave::baseRoots(hierarchy()))).value();
    return out;
  }();
  return trees[which];
}

std::vector<patchwave::Vec3> decode(const uint8_t* data, size_t size, size_t piece, bool finish, int tree) {
  auto decoder = patchwave::ZerotreeDecoder::create(treeOf(tree));
  for (size_t at = 0; at < size && decoder->status().ok(); at += piece)
    (void)decoder->feed(data + at, std::min(piece, size - at));
  if (finish) (void)decoder->finish();
  std::vector<patchwave::Vec3> details;
  decoder->view().dequantized(patchwave::QuantizerParams{1e-3, 2}, &details);
  return details;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const size_t piece = 1 + data[0] % 64;
  const bool finish = data[1] & 1;
  const int tree = (data[1] >> 1) % 3;
  data += 2;
  size -= 2;
  const auto whole = decode(data, size, size ? size : 1, finish, tree);
  const auto pieces = decode(data, size, piece, finish, tree);
  // Resuming must never change what is decoded.
  if (whole.size() != pieces.size()) __builtin_trap();
  for (size_t i = 0; i < whole.size(); ++i)
    if (!(whole[i] == pieces[i]) && !(whole[i] != whole[i])) __builtin_trap();
  return 0;
}
