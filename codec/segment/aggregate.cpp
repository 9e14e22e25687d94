// Aggregation of every level's vertex values onto one level of the hierarchy, through
// the hat functions of the nested meshes (linear subdivision's basis functions).
#include <cassert>

#include "segment/segment_stages.h"

namespace patchwave {
namespace {

// Half of a's weights plus half of b's, merged by vertex. a and b are the ends of an
// edge inside (or on) one coarse face, so at most three coarse vertices appear.
HatWeights midpoint(const HatWeights& a, const HatWeights& b) {
  HatWeights out{{kNone, kNone, kNone}, {0, 0, 0}};
  int n = 0;
  auto add = [&](uint32_t v, double w) {
    if (w == 0) return;
    for (int i = 0; i < n; ++i)
      if (out.vertex[i] == v) {
        out.weight[i] += w;
        return;
      }
    assert(n < 3);
    if (n == 3) return;
    out.vertex[n] = v;
    out.weight[n++] = w;
  };
  for (int i = 0; i < 3; ++i) add(a.vertex[i], 0.5 * a.weight[i]);
  for (int i = 0; i < 3; ++i) add(b.vertex[i], 0.5 * b.weight[i]);
  return out;
}

}  // namespace

std::vector<HatWeights> hatWeights(const Hierarchy& h, int coarse, int fine) {
  std::vector<HatWeights> w(h.vertexCount(fine));
  for (uint32_t v = 0; v < h.vertexCount(coarse); ++v) w[v] = {{v, kNone, kNone}, {1, 0, 0}};
  // Odd vertices of level j follow from level-j vertices, already known.
  for (int j = coarse; j < fine; ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const Edge& edge = h.edge(j, e);
      w[h.oddVertex(j, e)] = midpoint(w[edge.vertex[0]], w[edge.vertex[1]]);
    }
  return w;
}

std::vector<double> aggregateOnto(const Hierarchy& h, const std::vector<std::vector<double>>& perLevel, int support) {
  const uint32_t nv = h.vertexCount(support);
  std::vector<double> total(nv, 0.0);
  const int levels = int(perLevel.size());
  if (levels == 0) return total;

  // Finer levels: weights of every level's vertices over the support, once (levels are
  // nested prefixes, so level j's vertices are the first vertexCount(j) entries).
  if (levels - 1 > support) {
    const std::vector<HatWeights> down = hatWeights(h, support, levels - 1);
    for (int j = support + 1; j < levels; ++j) {
      std::vector<double> sum(nv, 0.0), weight(nv, 0.0);
      for (uint32_t w = 0; w < h.vertexCount(j); ++w)
        for (int i = 0; i < 3; ++i) {
          if (down[w].weight[i] == 0) continue;
          sum[down[w].vertex[i]] += down[w].weight[i] * perLevel[j][w];
          weight[down[w].vertex[i]] += down[w].weight[i];
        }
      // Every support vertex weighs 1 on itself, so weight >= 1.
      for (uint32_t v = 0; v < nv; ++v) total[v] += sum[v] / weight[v];
    }
  }
  for (uint32_t v = 0; v < nv && support < levels; ++v) total[v] += perLevel[support][v];
  // Coarser levels: linear interpolation at the support's vertices.
  for (int j = 0; j < support && j < levels; ++j) {
    const std::vector<HatWeights> up = hatWeights(h, j, support);
    for (uint32_t v = 0; v < nv; ++v)
      for (int i = 0; i < 3; ++i)
        if (up[v].weight[i] != 0) total[v] += up[v].weight[i] * perLevel[j][up[v].vertex[i]];
  }
  for (double& x : total) x /= double(levels);
  return total;
}

}  // namespace patchwave
