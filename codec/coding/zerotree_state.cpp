// State shared by the zerotree encoder and decoder: the trees below the roots, the lists,
// the reconstruction, and the order of the passes.
#include <algorithm>
#include <cmath>
#include <string>

#include "context_priors.h"
#include "core/message.h"
#include "zerotree_walker.h"

namespace patchwave {
namespace zerotree_detail {

Status initState(const CoefficientTree* tree, State* s) {
  if (!tree) return InvalidArgument("zerotree: no tree");
  const int L = tree->levels;
  if (L > kMaxLevels) return InvalidArgument(str("zerotree: more than ", kMaxLevels, " levels"));
  const uint32_t nodes = tree->size();
  if (tree->level.size() != nodes || tree->parent.size() != nodes || tree->firstChild.size() != size_t(nodes) + 1 ||
      tree->rootCount > nodes)
    return InvalidArgument("zerotree: inconsistent tree");
  uint32_t setsA = 0, setsB = 0;
  for (uint32_t i = 0; i < nodes; ++i) {
    setsA += tree->level[i] + 1 < L;
    setsB += tree->level[i] + 2 < L;
  }
  s->tree = tree;
  s->levels = L;
  s->treeSize = nodes;
  for (ComponentState& cs : s->component) {
    // Each coefficient enters the LIP and the LSP at most once and each set the LIS at
    // most once as type A and once as type B: these capacities hold whatever the bits.
    // The lists are left uninitialised (the walk writes an entry before it reads it);
    // the reconstruction is zeroed here, once: a view before the header has arrived
    // (or after a bad one) reads zeros.
    cs.lip.resize(nodes);
    cs.lsp.resize(nodes);
    cs.lis.resize(size_t(setsA) + setsB);
    cs.mag.assign(nodes, 0);
    cs.plane.assign(nodes, 0);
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
    for (uint32_t r = 0; r < s->tree->rootCount; ++r) {
      cs.lip[cs.lipSize++] = r;
      if (levelOf(*s, r) + 1 < s->levels) cs.lis[cs.lisSize++] = r;
    }
  }
  s->models.fill(BitModel{});
  if (contexts == ContextMode::kPrimed)
    for (int i = 0; i < kModelCount; ++i)
      if (kContextPriors[i] != BitModel::kHalf) s->models[i] = BitModel{kContextPriors[i], kPriorSeen};
  s->cursor = Cursor{};
  s->cursor.plane = top;
  s->decisions = 0;
}

}  // namespace zerotree_detail

uint32_t coefficientCount(const Hierarchy& h) { return h.vertexCount(h.levels()) - h.vertexCount(0); }

int coefficientLevel(const Hierarchy& h, uint32_t k) {
  const uint32_t v0 = h.vertexCount(0);
  int j = 0;
  while (j + 1 < h.levels() && k >= h.vertexCount(j + 1) - v0) ++j;
  return j;
}

std::vector<uint32_t> baseRoots(const Hierarchy& h) {
  std::vector<uint32_t> roots(h.levels() > 0 ? h.edgeCount(0) : 0);
  for (uint32_t e = 0; e < roots.size(); ++e) roots[e] = e;
  return roots;
}

StatusOr<CoefficientTree> buildCoefficientTree(const Hierarchy& h, const std::vector<uint32_t>& roots,
                                               const TreeFilter& filter, bool withGlobalMap) {
  const int L = h.levels();
  if (L > kMaxLevels) return InvalidArgument(str("zerotree: more than ", kMaxLevels, " levels"));
  CoefficientTree t;
  t.levels = L;
  t.coefficientCount = coefficientCount(h);
  std::array<uint32_t, 14> offset{};
  for (int j = 0; j <= L; ++j) offset[j] = h.vertexCount(j) - h.vertexCount(0);
  auto levelOfK = [&](uint32_t k) {
    int j = 0;
    while (k >= offset[j + 1]) ++j;
    return j;
  };
  // Breadth-first from the roots: every node gets its local index before its children.
  std::vector<uint8_t> seen;
  if (!withGlobalMap) seen.assign(t.coefficientCount, 0);
  if (withGlobalMap) t.localOf.assign(t.coefficientCount, kNone);
  auto mark = [&](uint32_t k) {
    if (withGlobalMap) {
      if (t.localOf[k] != kNone) return false;
      t.localOf[k] = uint32_t(t.coefficient.size());
    } else {
      if (seen[k]) return false;
      seen[k] = 1;
    }
    return true;
  };
  for (const uint32_t r : roots) {
    if (r >= t.coefficientCount)
      return InvalidArgument(str("zerotree: root ", r, " is not a coefficient (", t.coefficientCount, ")"));
    if (!mark(r)) return InvalidArgument(str("zerotree: root ", r, " repeats"));
    t.coefficient.push_back(r);
    t.level.push_back(uint8_t(levelOfK(r)));
    t.parent.push_back(kNone);
  }
  t.rootCount = uint32_t(roots.size());
  t.firstChild.push_back(t.rootCount);
  for (uint32_t i = 0; i < t.coefficient.size(); ++i) {
    const uint32_t k = t.coefficient[i];
    const int j = t.level[i];
    if (j + 1 < L) {
      uint32_t child[4];
      const int n = h.edgeChildren(j, k - offset[j], child);
      int kept = 0;
      for (int c = 0; c < n; ++c) {
        const uint32_t x = child[c] + offset[j + 1];
        if (!filter.keeps(x)) continue;
        if (!mark(x)) return InvalidArgument(str("zerotree: coefficient ", x, " lies below two roots"));
        t.coefficient.push_back(x);
        t.level.push_back(uint8_t(j + 1));
        t.parent.push_back(i);
        ++kept;
      }
      if (kept == 0) return InvalidArgument(str("zerotree: coefficient ", k, " of level ", j, " keeps no children"));
    }
    t.firstChild.push_back(uint32_t(t.coefficient.size()));
  }
  return t;
}

void ZerotreeView::scatter(const QuantizerParams& params, std::vector<Vec3>* details) const {
  const CoefficientTree& t = *s_->tree;
  if (details->size() < t.coefficientCount) details->resize(t.coefficientCount, Vec3::Zero());
  // dequantize() scales by 2^(level - shift) with ldexp, a library call; multiplying by
  // that power of two is the same correctly rounded product (one rounding either way).
  std::array<std::array<double, kMaxLevels + 1>, 3> scale{};
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j <= kMaxLevels; ++j) scale[c][j] = std::ldexp(1.0, j - (c == 0 ? params.normalShift : 0));
  for (uint32_t i = 0; i < t.size(); ++i) {
    Vec3& out = (*details)[t.coefficient[i]];
    const int j = t.level[i];
    for (int c = 0; c < 3; ++c) out[c] = nodeSignificant(c, i) ? (nodeValue(c, i) * params.step) * scale[c][j] : 0.0;
  }
}

void ZerotreeView::dequantized(const QuantizerParams& params, std::vector<Vec3>* details) const {
  details->assign(coefficientCount(), Vec3::Zero());
  scatter(params, details);
}

int ZerotreeView::planesCompleted() const {
  int top = -1;
  for (const auto& cs : s_->component) top = std::max(top, cs.topPlane);
  const auto& cur = s_->cursor;
  if (cur.plane < 0) return top + 1;
  return top - cur.plane + (cur.stage >= zerotree_detail::kStages ? 1 : 0);
}

}  // namespace patchwave
