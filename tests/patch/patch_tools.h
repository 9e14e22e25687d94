// Shared by the patch tools (bench_patch_coding, train_priors; not tests): a semi-regular
// mesh read with its hierarchy, a segmentation by rule, and a layout's streams coded.
#pragma once

#include <cstdio>
#include <optional>
#include <vector>

#include "coding/coding.h"
#include "patch/patches.h"
#include "patchwave/io.h"
#include "patchwave/semi_regular.h"
#include "segment/segment_stages.h"
#include "wavelet/transform.h"

namespace patchwave::tools {

struct SemiRegularInput {
  SemiRegularMesh sr;
  Hierarchy h;
  double diagonal = 0;  // of the positions' bounding box
};

// The semi-regular mesh at `path`, or nothing (after saying why on stderr).
inline std::optional<SemiRegularInput> readSemiRegular(const char* path) {
  auto mesh = readMesh(path);
  if (!mesh.ok()) {
    std::fprintf(stderr, "%s\n", mesh.status().message().c_str());
    return std::nullopt;
  }
  auto sr = detectSubdivision(*mesh);
  if (!sr.ok() || sr->levels == 0) {
    std::fprintf(stderr, "%s: not a semi-regular mesh\n", path);
    return std::nullopt;
  }
  auto h = Hierarchy::build(sr->baseVertexCount, sr->baseFaces, sr->levels);
  if (!h.ok()) {
    std::fprintf(stderr, "%s: %s\n", path, h.status().message().c_str());
    return std::nullopt;
  }
  const double diagonal = boundingBox(sr->positions).diagonal();
  return SemiRegularInput{std::move(sr).value(), std::move(h).value(), diagonal};
}

// The base faces' patches by one rule (Butterfly details, default options), or nothing.
inline std::optional<Partition> segmentByRule(const SemiRegularInput& in, AggregationRule rule) {
  SegmentOptions so;
  so.rule = rule;
  auto part = segmentSurface(in.h, in.sr.positions, WaveletFilter::kButterfly, so);
  if (!part.ok()) return std::nullopt;
  return std::move(part).value();
}

// Every stream of `layout` coded from `details` (analyzePatches) at `params`.
inline std::vector<ZerotreeStream> codeStreams(const Hierarchy& h, const PatchLayout& layout,
                                               const std::vector<Vec3>& details, const QuantizerParams& params,
                                               const ZerotreeOptions& options = {}) {
  std::vector<ZerotreeStream> out;
  for (uint32_t s = 0; s < layout.streamCount(); ++s) {
    auto tree = layout.tree(h, s);
    if (!tree.ok()) continue;
    auto q = quantizeTree(*tree, details, params);
    if (!q.ok()) continue;
    auto z = encodeZerotree(*tree, *q, options);
    if (z.ok()) out.push_back(std::move(z).value());
  }
  return out;
}

}  // namespace patchwave::tools
