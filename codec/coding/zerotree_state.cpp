// State shared by the zerotree encoder and decoder: the trees below the roots, the lists,
// the reconstruction, and the order of the passes.
#include <algorithm>
#include <string>

#include "zerotree_walker.h"

namespace patchwave {
namespace zerotree_detail {

Status initState(const Hierarchy& hierarchy, const std::vector<uint32_t>& roots, State* s) {
  const int L = hierarchy.levels();
  if (L > 12) return InvalidArgument("zerotree: more than 12 levels");
  s->hierarchy = &hierarchy;
  s->levels = L;
  s->offset.fill(0);
  for (int j = 0; j <= L; ++j) s->offset[j] = hierarchy.vertexCount(j) - hierarchy.vertexCount(0);
  const uint32_t count = s->offset[L];

  // Walk the trees once: every node must belong to exactly one root's tree.
  std::vector<uint8_t> seen(count, 0);
  std::vector<uint32_t> stack;
  uint32_t nodes = 0, setsA = 0, setsB = 0;
  for (const uint32_t r : roots) {
    if (r >= count)
      return InvalidArgument("zerotree: root " + std::to_string(r) + " is not a coefficient (" +
                             std::to_string(count) + ")");
    stack.push_back(r);
    while (!stack.empty()) {
      const uint32_t k = stack.back();
      stack.pop_back();
      if (seen[k])
        return InvalidArgument("zerotree: root " + std::to_string(r) +
                               " repeats or overlaps another root's tree");
      seen[k] = 1;
      ++nodes;
      const int j = levelOf(*s, k);
      setsA += j + 1 < L;
      setsB += j + 2 < L;
      uint32_t child[4];
      const int n = childrenOf(*s, k, j, child);
      for (int i = 0; i < n; ++i) stack.push_back(child[i]);
    }
  }
  s->roots = roots;
  s->treeSize = nodes;
  for (ComponentState& cs : s->component) {
    // Each coefficient enters the LIP and the LSP at most once and each set the LIS at
    // most once as type A and once as type B: these capacities hold whatever the bits.
    cs.lip.assign(nodes, 0);
    cs.lsp.assign(nodes, 0);
    cs.lis.assign(size_t(setsA) + setsB, 0);
    cs.mag.assign(count, 0);
    cs.plane.assign(count, 0);
  }
  return Status::Ok();
}

void startStream(State* s, const std::array<int, 3>& planes, PassOrder order, ContextMode contexts) {
  s->order = order;
  s->contexts = contexts;
  int stage = 0;
  if (order == PassOrder::kPassMajor) {
    for (int pass = 0; pass < 3; ++pass)
      for (int c = 0; c < 3; ++c) s->stages[stage++] = uint8_t(pass * 3 + c);
  } else {
    for (int c = 0; c < 3; ++c)
      for (int pass = 0; pass < 3; ++pass) s->stages[stage++] = uint8_t(pass * 3 + c);
  }
  int top = -1;
  for (int c = 0; c < 3; ++c) {
    ComponentState& cs = s->component[c];
    cs.topPlane = planes[c] - 1;
    top = std::max(top, cs.topPlane);
    cs.lipSize = cs.lisSize = cs.lspSize = cs.refineEnd = 0;
    std::fill(cs.mag.begin(), cs.mag.end(), 0);
    std::fill(cs.plane.begin(), cs.plane.end(), 0);
    for (const uint32_t r : s->roots) {
      cs.lip[cs.lipSize++] = r;
      if (levelOf(*s, r) + 1 < s->levels) cs.lis[cs.lisSize++] = r;
    }
  }
  s->models.fill(BitModel{});
  s->cursor = Cursor{};
  s->cursor.plane = top;
  s->decisions = 0;
}

}  // namespace zerotree_detail

std::vector<uint32_t> baseRoots(const Hierarchy& h) {
  std::vector<uint32_t> roots(h.levels() > 0 ? h.edgeCount(0) : 0);
  for (uint32_t e = 0; e < roots.size(); ++e) roots[e] = e;
  return roots;
}

void ZerotreeView::dequantized(const QuantizerParams& params, std::vector<Vec3>* details) const {
  details->assign(coefficientCount(), Vec3::Zero());
  for (int j = 0; j < s_->levels; ++j)
    for (uint32_t k = s_->offset[j]; k < s_->offset[j + 1]; ++k)
      for (int c = 0; c < 3; ++c)
        if (significant(c, k)) (*details)[k][c] = dequantize(value(c, k), c, j, params);
}

int ZerotreeView::planesCompleted() const {
  int top = -1;
  for (const auto& cs : s_->component) top = std::max(top, cs.topPlane);
  const auto& cur = s_->cursor;
  if (cur.plane < 0) return top + 1;
  return top - cur.plane + (cur.stage >= zerotree_detail::kStages ? 1 : 0);
}

}  // namespace patchwave
