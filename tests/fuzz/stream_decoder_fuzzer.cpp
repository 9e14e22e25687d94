// The zerotree stream decoder on arbitrary bytes, fed in pieces whose sizes the first
// bytes choose: never a crash, bounded memory, and the same result whatever the pieces.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "patchwave/coding.h"
#include "patchwave/hierarchy.h"
#include "support/test_meshes.h"

namespace {

const patchwave::Hierarchy& hierarchy() {
  static const patchwave::Hierarchy h = [] {
    const patchwave::TriMesh ico = patchwave::test::icosahedron();
    return std::move(patchwave::Hierarchy::build(12, ico.triangles, 3)).value();
  }();
  return h;
}

std::vector<patchwave::Vec3> decode(const uint8_t* data, size_t size, size_t piece, bool finish) {
  auto decoder = patchwave::ZerotreeDecoder::create(hierarchy(), patchwave::baseRoots(hierarchy()));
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
  data += 2;
  size -= 2;
  const auto whole = decode(data, size, size ? size : 1, finish);
  const auto pieces = decode(data, size, piece, finish);
  // Resuming must never change what is decoded.
  if (whole.size() != pieces.size()) __builtin_trap();
  for (size_t i = 0; i < whole.size(); ++i)
    if (!(whole[i] == pieces[i]) && !(whole[i] != whole[i])) __builtin_trap();
  return 0;
}
