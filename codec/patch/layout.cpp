// The patch layout: owner stream of every coefficient, the seams (one per pair of
// neighbouring patches), their chains at every level, and every stream's tree roots.
// Everything follows from the base connectivity and the partition, so encoder and
// decoder build the same layout.
#include <algorithm>
#include <string>

#include "core/message.h"
#include "core/sort.h"
#include "patch/patches.h"

namespace patchwave {
namespace {

struct Chain {
  std::vector<uint32_t> point;  // point.size() = edge.size() + 1; closed: back == front
  std::vector<uint32_t> edge;
  std::vector<uint32_t> baseEdge;  // per segment
  bool closed = false;
};

// Chains of one seam at level 0: paths through vertices where exactly two of its edges
// meet, then the loops that are left. Vertices are taken in increasing order, each one's
// edges in the order of `edges` (sorted vectors rather than maps: less code).
std::vector<Chain> baseChains(const Hierarchy& h, const std::vector<uint32_t>& edges) {
  std::vector<uint32_t> vertices;
  for (const uint32_t e : edges)
    for (const uint32_t v : h.edge(0, e).vertex) vertices.push_back(v);
  sortNumbers(&vertices);
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  auto slot = [&](uint32_t v) {
    return size_t(std::lower_bound(vertices.begin(), vertices.end(), v) - vertices.begin());
  };
  std::vector<std::vector<uint32_t>> incident(vertices.size());
  for (const uint32_t e : edges)
    for (const uint32_t v : h.edge(0, e).vertex) incident[slot(v)].push_back(e);
  std::vector<uint8_t> used(h.edgeCount(0), 0);
  std::vector<Chain> chains;
  auto walk = [&](uint32_t start, uint32_t firstEdge) {
    Chain c;
    c.point.push_back(start);
    uint32_t v = start, e = firstEdge;
    for (;;) {
      used[e] = 1;
      const Edge& ed = h.edge(0, e);
      const uint32_t w = ed.vertex[0] == v ? ed.vertex[1] : ed.vertex[0];
      c.edge.push_back(e);
      c.baseEdge.push_back(e);
      c.point.push_back(w);
      v = w;
      const std::vector<uint32_t>& around = incident[slot(v)];
      if (around.size() != 2 || v == start) break;
      const uint32_t next = around[0] == e ? around[1] : around[0];
      if (used[next]) break;
      e = next;
    }
    c.closed = c.point.back() == c.point.front();
    chains.push_back(std::move(c));
  };
  for (size_t i = 0; i < vertices.size(); ++i)
    if (incident[i].size() != 2)
      for (const uint32_t e : incident[i])
        if (!used[e]) walk(vertices[i], e);
  for (const uint32_t e : edges)
    if (!used[e]) walk(h.edge(0, e).vertex[0], e);
  return chains;
}

// The chain one level finer: every segment split at its odd vertex.
Chain refineChain(const Hierarchy& h, int level, const Chain& c) {
  Chain f;
  f.closed = c.closed;
  for (size_t i = 0; i < c.edge.size(); ++i) {
    const uint32_t e = c.edge[i];
    uint32_t child[4];
    h.edgeChildren(level, e, child);  // child[0] at vertex[0], child[1] at vertex[1]
    const bool forward = h.edge(level, e).vertex[0] == c.point[i];
    f.point.push_back(c.point[i]);
    f.point.push_back(h.oddVertex(level, e));
    f.edge.push_back(forward ? child[0] : child[1]);
    f.edge.push_back(forward ? child[1] : child[0]);
    f.baseEdge.push_back(c.baseEdge[i]);
    f.baseEdge.push_back(c.baseEdge[i]);
  }
  f.point.push_back(c.point.back());
  return f;
}

// Sorts segments by edge. A seam edge lies in one segment, so each goes where its edge's
// number sorts (the numbers sorted alone: std::sort of segments took 7 KB of WebAssembly).
void sortByEdge(std::vector<SeamSegment>* segments) {
  std::vector<uint32_t> edges(segments->size());
  for (size_t i = 0; i < edges.size(); ++i) edges[i] = (*segments)[i].edge;
  sortNumbers(&edges);
  std::vector<SeamSegment> sorted(edges.size());
  for (const SeamSegment& g : *segments)
    sorted[size_t(std::lower_bound(edges.begin(), edges.end(), g.edge) - edges.begin())] = g;
  segments->swap(sorted);
}

}  // namespace

StatusOr<PatchLayout> PatchLayout::build(const Hierarchy& h, const std::vector<uint32_t>& patchOfBaseFace,
                                         uint32_t patchCount) {
  if (patchCount == 0) return InvalidArgument("patch layout: no patches");
  if (patchOfBaseFace.size() != h.faceCount(0))
    return InvalidArgument(
        str("patch layout: ", patchOfBaseFace.size(), " patch ids for ", h.faceCount(0), " base faces"));
  for (uint32_t f = 0; f < patchOfBaseFace.size(); ++f)
    if (patchOfBaseFace[f] >= patchCount)
      return InvalidArgument(
          str("patch layout: base face ", f, " names patch ", patchOfBaseFace[f], " of ", patchCount));
  const int L = h.levels();
  PatchLayout out;
  out.patchCount_ = patchCount;
  out.baseVertexCount_ = h.vertexCount(0);
  out.patchOfBaseFace_ = patchOfBaseFace;
  out.seamsOfPatch_ = std::vector<std::vector<uint32_t>>(patchCount);
  out.segments_ = std::vector<std::vector<SeamSegment>>(size_t(std::max(L, 0)));

  // Seams, numbered by the first base edge met (so each patch's list is increasing).
  std::vector<uint32_t> baseOwner(h.edgeCount(0));
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    const Edge& ed = h.edge(0, e);
    const uint32_t p0 = patchOfBaseFace[ed.face[0]];
    const uint32_t p1 = ed.isBoundary() ? p0 : patchOfBaseFace[ed.face[1]];
    if (p0 == p1) {
      baseOwner[e] = p0;
      continue;
    }
    const std::array<uint32_t, 2> pair{std::min(p0, p1), std::max(p0, p1)};
    uint32_t seam = kNone;
    for (const uint32_t s : out.seamsOfPatch_[pair[0]])
      if (out.seams_[s].patch == pair) {
        seam = s;
        break;
      }
    if (seam == kNone) {
      seam = uint32_t(out.seams_.size());
      SeamInfo s;
      s.patch = pair;
      out.seams_.push_back(s);
      out.seamsOfPatch_[pair[0]].push_back(seam);
      out.seamsOfPatch_[pair[1]].push_back(seam);
    }
    out.seams_[seam].baseEdges.push_back(e);
    baseOwner[e] = patchCount + seam;
  }

  // Owners, level by level: a border edge inherits its parent's seam.
  if (L > 0) {
    out.owner_ = std::vector<uint32_t>(size_t(h.vertexCount(L)) - h.vertexCount(0));
    uint32_t offset = 0, previous = 0;
    for (int j = 0; j < L; ++j) {
      for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
        uint32_t o;
        if (j == 0) {
          o = baseOwner[e];
        } else {
          const Edge& ed = h.edge(j, e);
          const uint32_t p0 = patchOfBaseFace[Hierarchy::baseAncestor(j, ed.face[0])];
          const uint32_t p1 = ed.isBoundary() ? p0 : patchOfBaseFace[Hierarchy::baseAncestor(j, ed.face[1])];
          o = p0 == p1 ? p0 : out.owner_[previous + h.edgeParent(j, e)];
        }
        out.owner_[offset + e] = o;
      }
      previous = offset;
      offset += h.edgeCount(j);
    }
  }

  // Chains of every seam at every level, as segments sorted by edge.
  for (const SeamInfo& s : out.seams_) {
    std::vector<Chain> chains = baseChains(h, s.baseEdges);
    for (int j = 0; j < L; ++j) {
      for (const Chain& c : chains) {
        const size_t m = c.edge.size();
        for (size_t i = 0; i < m; ++i) {
          SeamSegment g;
          g.edge = c.edge[i];
          g.baseEdge = c.baseEdge[i];
          g.x0 = c.point[i];
          g.x1 = c.point[i + 1];
          if (i > 0)
            g.o0 = c.point[i - 1];
          else if (c.closed && m > 2)
            g.o0 = c.point[m - 1];
          if (i + 2 <= m)
            g.o1 = c.point[i + 2];
          else if (c.closed && m > 2)
            g.o1 = c.point[i + 2 - m];
          out.segments_[j].push_back(g);
        }
      }
      if (j + 1 < L)
        for (Chain& c : chains) c = refineChain(h, j, c);
    }
  }
  for (auto& level : out.segments_) sortByEdge(&level);

  // Roots: coefficients whose parent belongs to another stream (or that have none).
  out.roots_ = std::vector<std::vector<uint32_t>>(out.streamCount());
  if (L > 0) {
    uint32_t offset = 0, previous = 0;
    for (int j = 0; j < L; ++j) {
      for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
        const uint32_t k = offset + e;
        const uint32_t o = out.owner_[k];
        if (j == 0 || out.owner_[previous + h.edgeParent(j, e)] != o) out.roots_[o].push_back(k);
      }
      previous = offset;
      offset += h.edgeCount(j);
    }
  }
  return out;
}

std::vector<uint32_t> PatchLayout::streamsOfPatch(uint32_t p) const {
  std::vector<uint32_t> out{p};
  for (const uint32_t s : seamsOfPatch_[p]) out.push_back(patchCount_ + s);
  return out;
}

StatusOr<CoefficientTree> PatchLayout::tree(const Hierarchy& h, uint32_t stream) const {
  if (stream >= streamCount()) return InvalidArgument(str("patch layout: no stream ", stream));
  return buildCoefficientTree(h, roots_[stream], TreeFilter{owner_.data(), stream});
}

}  // namespace patchwave
