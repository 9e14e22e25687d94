// The zerotree traversal shared by encoder and decoder: one piece of code walks the lists
// in both directions, over an IO policy that either encodes the true bit (encoder) or
// decodes it (decoder). The walk is an explicit state machine: every decision is preceded
// by io.ready(model), and when that says "not yet" the cursor in State already names the
// next decision, so walk() can return and later resume exactly there.
//
// IO policy:
//   bool ready(const BitModel* model);                  before each decision, its model
//   int decide(Kind, int c, uint32_t k, int n, BitModel* model);   model null: bypass
//   void significant(int c, uint32_t k, int n);         k became significant at plane n
//   void refined(int c, uint32_t k, int n);             bit n of k is known
//   void passEnd();                                     a (pass, component) stage ended
#pragma once

#include <algorithm>
#include <cassert>

#include "coding/coding.h"

namespace patchwave::zerotree_detail {

inline constexpr uint32_t kTypeB = 0x80000000u;
inline constexpr uint32_t kIndexMask = 0x7fffffffu;

enum Pass : uint8_t { kLipPass = 0, kLisPass = 1, kRefinePass = 2 };
enum class Kind : uint8_t { kCoefSig, kChildSig, kSetA, kSetB, kSign, kRefine };

// ---- Tree structure over local node indices (CoefficientTree) ---------------------

inline int levelOf(const State& s, uint32_t k) { return s.tree->level[k]; }

// Children of node k (of level j) as node indices; 0 on level L-1.
inline int childrenOf(const State& s, uint32_t k, int /*j*/, uint32_t out[4]) {
  const CoefficientTree& t = *s.tree;
  const uint32_t begin = t.firstChild[k], end = t.firstChild[k + 1];
  for (uint32_t i = begin; i < end; ++i) out[i - begin] = i;
  return int(end - begin);
}

inline uint32_t parentOf(const State& s, uint32_t k, int /*j*/) { return s.tree->parent[k]; }

// Builds the lists and cursor for the trees of `tree`; `planes` per component from the
// stream header. Allocates everything the walk will ever need.
Status initState(const CoefficientTree* tree, State* s);
// Once per state, after initState (which zeroed the reconstruction).
void startStream(State* s, const std::array<int, 3>& planes, PassOrder order, ContextMode contexts);

// ---- Contexts ----------------------------------------------------------------------
// Layout of State::models (kModelCount entries).
inline constexpr int kCtxLip = 0;        // 2 classes x 4 levels x parent sig 2 x siblings 3
inline constexpr int kCtxChild = 48;     //   ... x "last child, all earlier zero" 2
inline constexpr int kCtxSetA = 144;     // 2 x 4 x own sig 2
inline constexpr int kCtxSetB = 160;     // 2 x 4 x significant children 0/1/2+
inline constexpr int kCtxRefine = 184;   // 2 x 4 x first refinement 2
inline constexpr int kCtxSign = 200;     // 3 components x parent not significant / + / -
inline constexpr int kCtxPerKind = 210;  // one per Kind
inline constexpr int kCtxSingle = 220;
static_assert(kCtxSingle < kModelCount, "context layout exceeds the model table");

// Measured on the bunny and synthetic data (bench_coding): the two tangents share models
// (a class each: 0.1-0.3% larger); levels 3+ share one (6 classes: no better); a flag for
// "another component of this coefficient is significant", the children's significance in
// the LIP, the parent's and siblings' in type-A sets, the parent's in refinement: each
// gained nothing (< 0.05%).
inline int componentClass(int c) { return c == 0 ? 0 : 1; }
inline int levelClass(int j) { return j < 3 ? j : 3; }

// kFull and kPrimed share the layout above (they differ only in the models' start).
inline bool fullContexts(ContextMode mode) { return mode == ContextMode::kFull || mode == ContextMode::kPrimed; }

inline BitModel* model(State& s, Kind kind, int full) {
  if (fullContexts(s.contexts)) return &s.models[full];
  if (s.contexts == ContextMode::kPerKind) return &s.models[kCtxPerKind + int(kind)];
  return &s.models[kCtxSingle];
}

inline int countSignificant(const ComponentState& cs, const uint32_t* k, int n, uint32_t skip) {
  int count = 0;
  for (int i = 0; i < n; ++i) count += (k[i] != skip && cs.mag[k[i]] != 0);
  return count;
}

// A coefficient of the LIP: its parent's and its siblings' significance.
inline int lipContext(const State& s, int c, uint32_t k) {
  const ComponentState& cs = s.component[c];
  const int j = levelOf(s, k);
  int parentSig = 0, siblings = 0;
  const uint32_t p = parentOf(s, k, j);
  if (p != kNone) {
    parentSig = cs.mag[p] != 0;
    uint32_t sib[4];
    const int n = childrenOf(s, p, j - 1, sib);
    siblings = std::min(2, countSignificant(cs, sib, n, k));
  }
  return kCtxLip + ((componentClass(c) * 4 + levelClass(j)) * 2 + parentSig) * 3 + siblings;
}

// ---- The walk ----------------------------------------------------------------------

enum class WalkResult { kDone, kSuspended };

template <class IO>
class Walker {
 public:
  Walker(State& s, IO& io) : s_(s), io_(io) {}

  WalkResult run() {
    Cursor& cur = s_.cursor;
    for (;;) {
      if (cur.plane < 0) return WalkResult::kDone;
      if (cur.stage == kStages) {
        nextPlane();
        continue;
      }
      const int pass = s_.stages[cur.stage] / 3, c = s_.stages[cur.stage] % 3;
      ComponentState& cs = s_.component[c];
      if (cs.topPlane >= cur.plane) {
        bool complete = false;
        switch (pass) {
          case kLipPass:
            complete = lipPass(c, cs);
            break;
          case kLisPass:
            complete = lisPass(c, cs);
            break;
          default:
            complete = refinePass(c, cs);
            break;
        }
        if (!complete) return WalkResult::kSuspended;
        io_.passEnd();
      }
      ++cur.stage;
      cur.read = cur.write = 0;
      cur.phase = cur.child = 0;
    }
  }

 private:
  void nextPlane() {
    Cursor& cur = s_.cursor;
    --cur.plane;
    cur.stage = 0;
    for (ComponentState& cs : s_.component) cs.refineEnd = cs.lspSize;
  }

  // Before each decision, with the model it will be coded with (null: bypass).
  bool gate(const BitModel* m) {
    if (s_.decisions >= s_.decisionLimit) return false;
    return io_.ready(m);
  }

  int decide(Kind kind, int c, uint32_t k, BitModel* m) {
    ++s_.decisions;
    return io_.decide(kind, c, k, s_.cursor.plane, m);
  }

  // A sign tends to repeat its parent's (smooth surfaces bend the same way at both
  // scales): worth 4-14% on the normal, 0.5% on the tangents; else bypass.
  BitModel* signModel(int c, uint32_t k) {
    if (!fullContexts(s_.contexts)) return nullptr;
    const uint32_t p = parentOf(s_, k, levelOf(s_, k));
    const int32_t pm = p == kNone ? 0 : s_.component[c].mag[p];
    return &s_.models[kCtxSign + c * 3 + (pm == 0 ? 0 : pm > 0 ? 1 : 2)];
  }

  void becomeSignificant(int c, ComponentState& cs, uint32_t k, int negative) {
    const int n = s_.cursor.plane;
    cs.mag[k] = negative ? -(int32_t(1) << n) : (int32_t(1) << n);
    cs.plane[k] = int8_t(n);
    cs.lsp[cs.lspSize++] = k;
    io_.significant(c, k, n);
  }

  // 1. Sorting, LIP: is each listed coefficient significant now? (phase 1: its sign)
  bool lipPass(int c, ComponentState& cs) {
    Cursor& cur = s_.cursor;
    while (cur.read < cs.lipSize) {
      const uint32_t k = cs.lip[cur.read];
      if (cur.phase == 0) {
        BitModel* m = model(s_, Kind::kCoefSig, lipContext(s_, c, k));
        if (!gate(m)) return false;
        if (!decide(Kind::kCoefSig, c, k, m)) {
          cs.lip[cur.write++] = k;
          ++cur.read;
          continue;
        }
        cur.phase = 1;
      }
      BitModel* m = signModel(c, k);
      if (!gate(m)) return false;
      becomeSignificant(c, cs, k, decide(Kind::kSign, c, k, m));
      cur.phase = 0;
      ++cur.read;
    }
    cs.lipSize = cur.write;
    return true;
  }

  // 2. Sorting, LIS. Kept entries move down to `write`; new entries go to the end and
  // are visited in this same pass.
  bool lisPass(int c, ComponentState& cs) {
    Cursor& cur = s_.cursor;
    while (cur.read < cs.lisSize) {
      const uint32_t entry = cs.lis[cur.read];
      const uint32_t k = entry & kIndexMask;
      const int j = levelOf(s_, k);
      uint32_t child[4];
      const int nc = childrenOf(s_, k, j, child);
      const int cls = componentClass(c) * 4 + levelClass(j);
      if (entry & kTypeB) {
        // Type B, L(e): any grandchild or deeper significant? Then each child becomes a
        // type-A set of its own.
        const int sigChildren = std::min(2, countSignificant(cs, child, nc, kNone));
        BitModel* m = model(s_, Kind::kSetB, kCtxSetB + cls * 3 + sigChildren);
        if (!gate(m)) return false;
        if (!decide(Kind::kSetB, c, k, m)) {
          cs.lis[cur.write++] = entry;
          ++cur.read;
          continue;
        }
        for (int i = 0; i < nc; ++i) cs.lis[cs.lisSize++] = child[i];
        ++cur.read;
        continue;
      }
      // Type A, D(e): any descendant significant? Then code each child (phase 1: its
      // significance, phase 2: its sign).
      if (cur.phase == 0) {
        const int ownSig = cs.mag[k] != 0;
        BitModel* m = model(s_, Kind::kSetA, kCtxSetA + cls * 2 + ownSig);
        if (!gate(m)) return false;
        if (!decide(Kind::kSetA, c, k, m)) {
          cs.lis[cur.write++] = entry;
          ++cur.read;
          continue;
        }
        cur.phase = 1;
        cur.child = 0;
      }
      const int parentSig = cs.mag[k] != 0;
      const int childCls = componentClass(c) * 4 + levelClass(j + 1);
      while (cur.child < nc) {
        const uint32_t x = child[cur.child];
        if (cur.phase == 1) {
          const int earlier = countSignificant(cs, child, cur.child, kNone);
          const int lastAllZero = cur.child == nc - 1 && earlier == 0;
          const int ctx = kCtxChild + (((childCls * 2 + parentSig) * 3 + std::min(2, earlier)) * 2 + lastAllZero);
          BitModel* m = model(s_, Kind::kChildSig, ctx);
          if (!gate(m)) return false;
          if (!decide(Kind::kChildSig, c, x, m)) {
            cs.lip[cs.lipSize++] = x;
            ++cur.child;
            continue;
          }
          cur.phase = 2;
        }
        BitModel* m = signModel(c, x);
        if (!gate(m)) return false;
        becomeSignificant(c, cs, x, decide(Kind::kSign, c, x, m));
        cur.phase = 1;
        ++cur.child;
      }
      // D(e) is coded; L(e) stays pending if there are grandchildren.
      if (j + 2 < s_.levels) cs.lis[cs.lisSize++] = k | kTypeB;
      cur.phase = 0;
      cur.child = 0;
      ++cur.read;
    }
    cs.lisSize = cur.write;
    return true;
  }

  // 3. Refinement: bit n of every coefficient found significant in an earlier plane.
  bool refinePass(int c, ComponentState& cs) {
    Cursor& cur = s_.cursor;
    const int n = cur.plane;
    while (cur.read < cs.refineEnd) {
      const uint32_t k = cs.lsp[cur.read];
      const int32_t m = cs.mag[k];
      const uint32_t magnitude = uint32_t(m < 0 ? -m : m);
      const int first = magnitude == (uint32_t(1) << cs.plane[k]);
      const int ctx = kCtxRefine + (componentClass(c) * 4 + levelClass(levelOf(s_, k))) * 2 + first;
      BitModel* bitModel = model(s_, Kind::kRefine, ctx);
      if (!gate(bitModel)) return false;
      if (decide(Kind::kRefine, c, k, bitModel)) cs.mag[k] = m < 0 ? m - (int32_t(1) << n) : m + (int32_t(1) << n);
      cs.plane[k] = int8_t(n);
      io_.refined(c, k, n);
      ++cur.read;
    }
    return true;
  }

  State& s_;
  IO& io_;
};

template <class IO>
WalkResult walk(State& s, IO& io) {
  return Walker<IO>(s, io).run();
}

}  // namespace patchwave::zerotree_detail
