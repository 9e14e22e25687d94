// The segmentation pipeline (segment.h), its statistics and its picture colours.
#include <algorithm>
#include <cmath>
#include <string>

#include "segment/segment_stages.h"

namespace patchwave {
namespace {

size_t countFrom(const std::vector<uint8_t>& clusters, uint8_t atLeast) {
  return size_t(std::count_if(clusters.begin(), clusters.end(), [&](uint8_t c) { return c >= atLeast; }));
}

Rgb hsv(double h, double s, double v) {
  const double c = v * s, hp = h * 6.0;
  const double x = c * (1.0 - std::abs(std::fmod(hp, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  switch (int(hp) % 6) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  const double m = v - c;
  auto byte = [](double t) { return uint8_t(std::clamp(std::lround(255.0 * t), 0L, 255L)); };
  return {byte(r + m), byte(g + m), byte(b + m)};
}

}  // namespace

StatusOr<Partition> segment(const Hierarchy& h, const std::vector<Vec3>& details, const SegmentOptions& options) {
  const int levels = h.levels();
  if (levels < 1) return InvalidArgument("segmentation needs at least one subdivision level (wavelet details)");
  if (details.size() < detailOffset(h, levels))
    return InvalidArgument("segmentation needs " + std::to_string(detailOffset(h, levels)) + " details, got " +
                           std::to_string(details.size()));
  if (options.clusters < 1 || options.clusters > 16)
    return InvalidArgument("clusters must be 1 to 16, got " + std::to_string(options.clusters));
  if (!(options.trimSigmas > 0)) return InvalidArgument("trimSigmas must be positive");
  if (options.maxIterations < 1) return InvalidArgument("maxIterations must be at least 1");
  if (options.sizes.minFaces < -1) return InvalidArgument("minimum patch faces must be -1 (automatic) or at least 0");
  if (options.sizes.maxFaces < -1) return InvalidArgument("maximum patch faces must be -1 (automatic) or at least 0");
  if (options.rule != AggregationRule::kFirstLevel && options.rule != AggregationRule::kCoarsest)
    return InvalidArgument("unknown aggregation rule");

  Partition p;
  p.clusters = options.clusters;
  p.rule = options.rule;
  p.supportLevel = supportLevel(options.rule, levels);
  const int s = p.supportLevel;

  std::vector<std::vector<double>> angles;
  const std::vector<std::vector<double>> magnitudes =
      normalizedMagnitudes(h, details, options.trimSigmas, options.polarAngle ? &angles : nullptr);
  auto aggregate = [&](const std::vector<std::vector<double>>& perEdge) {
    std::vector<std::vector<double>> perVertex(levels);
    for (int j = 0; j < levels; ++j) perVertex[j] = vertexValues(h, j, perEdge[j]);
    return aggregateOnto(h, perVertex, s);
  };
  p.supportValue = aggregate(magnitudes);
  if (options.polarAngle) p.supportAngle = aggregate(angles);

  const int dims = options.polarAngle ? 2 : 1;
  std::vector<double> points(p.supportValue.size() * dims);
  for (size_t v = 0; v < p.supportValue.size(); ++v) {
    points[v * dims] = p.supportValue[v];
    if (options.polarAngle) points[v * dims + 1] = p.supportAngle[v];
  }
  KMeansResult km = kmeans(points, dims, options.clusters, options.maxIterations);
  p.vertexCluster = std::move(km.label);
  p.clusterCentre = std::move(km.centre);

  p.faceCluster.assign(levels + 1, {});
  p.faceCluster[s] = growRegions(h, s, p.vertexCluster, options.clusters);
  for (int j = s; j > 0; --j) p.faceCluster[j - 1] = projectToCoarser(p.faceCluster[j]);
  p.patchOfBaseFace = connectedPatches(h, 0, p.faceCluster[0], &p.clusterOfPatch);
  const uint32_t minFaces =
      options.sizes.minFaces >= 0 ? uint32_t(options.sizes.minFaces) : automaticMinPatchFaces(h.faceCount(0));
  const size_t merged = minFaces > 1 ? mergeSmallPatches(h, minFaces, &p.patchOfBaseFace, &p.clusterOfPatch) : 0;
  const uint32_t maxFaces =
      options.sizes.maxFaces >= 0 ? uint32_t(options.sizes.maxFaces) : std::max<uint32_t>(16, h.faceCount(0) / 8);
  const size_t regions = p.patchCount();  // the segmentation's, before cutting (Table 1)
  const size_t split = maxFaces > 0 ? splitLargePatches(h, maxFaces, &p.patchOfBaseFace, &p.clusterOfPatch) : 0;

  SegmentStatistics& st = p.stats;
  st.vertices = h.vertexCount(levels);
  st.faces = h.faceCount(levels);
  st.regions = regions;
  st.mergedRegions = merged;
  st.minPatchFaces = minFaces;
  st.splitRegions = split;
  st.maxPatchFaces = maxFaces;
  size_t roughFaces = 0;
  for (uint32_t f = 0; f < h.faceCount(0); ++f) roughFaces += p.clusterOfBaseFace(f) >= 1;
  st.roughShare = double(roughFaces) / double(h.faceCount(0));
  st.supportLevel = s;
  std::vector<uint8_t> supportPatches;
  connectedPatches(h, s, p.faceCluster[s], &supportPatches);
  st.supportRegions = supportPatches.size();
  st.supportRoughShare = double(countFrom(p.faceCluster[s], 1)) / double(h.faceCount(s));
  return p;
}

StatusOr<Partition> segmentSurface(const Hierarchy& h, const std::vector<Vec3>& positions, WaveletFilter filter,
                                   const SegmentOptions& options) {
  if (positions.size() < h.vertexCount(h.levels()))
    return InvalidArgument("segmentation needs " + std::to_string(h.vertexCount(h.levels())) + " positions, got " +
                           std::to_string(positions.size()));
  WaveletOptions wavelet;
  wavelet.filter = filter;
  wavelet.localFrame = true;
  return segment(h, analyze(h, positions, wavelet), options);
}

StatusOr<Partition> segmentSurface(const SemiRegularMesh& mesh, WaveletFilter filter, const SegmentOptions& options) {
  auto h = Hierarchy::build(mesh.baseVertexCount, mesh.baseFaces, mesh.levels);
  if (!h.ok()) return h.status();
  return segmentSurface(*h, mesh.positions, filter, options);
}

std::vector<Rgb> patchFaceColors(const Partition& p, int levels) {
  std::vector<Rgb> patchColor(p.patchCount());
  for (size_t i = 0; i < patchColor.size(); ++i) {
    // Golden-ratio steps spread hues evenly however many patches there are.
    const double hue = std::fmod(0.12 + 0.6180339887498949 * double(i), 1.0);
    const double rough = p.clusters > 1 ? double(p.clusterOfPatch[i]) / double(p.clusters - 1) : 1.0;
    patchColor[i] = hsv(hue, 0.65, 0.35 + 0.6 * rough);
  }
  std::vector<Rgb> colors(p.patchOfBaseFace.size() << (2 * levels));
  for (uint32_t f = 0; f < colors.size(); ++f)
    colors[f] = patchColor[p.patchOfBaseFace[Hierarchy::baseAncestor(levels, f)]];
  return colors;
}

}  // namespace patchwave
