// Manifold repair (manifold.h): which faces stay joined across each edge, the
// orientation over those joins, then one vertex per fan of joined faces.
#include "remesh/manifold.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/disjoint_sets.h"
#include "core/edge_key.h"

namespace patchwave::remeshing {

namespace {

// Half-edge h = 3 f + k of face f runs from its corner k to corner k + 1; corner k is
// also numbered h.
inline uint32_t nextOf(uint32_t h) { return h - h % 3 + (h % 3 + 1) % 3; }
inline uint32_t prevOf(uint32_t h) { return h - h % 3 + (h % 3 + 2) % 3; }

class Repairer {
 public:
  explicit Repairer(TriMesh* mesh)
      : mesh_(*mesh), faces_(mesh->triangles), partner_(3 * faces_.size(), kNone), cornerVertex_(partner_.size()) {}

  ManifoldRepair run() {
    joinEdges();
    orient();
    splitFans();
    while (cutSharedSheets()) splitFans();
    apply();
    return rep_;
  }

 private:
  uint32_t from(uint32_t h) const { return faces_[h / 3][h % 3]; }
  uint32_t to(uint32_t h) const { return faces_[h / 3][(h % 3 + 1) % 3]; }
  uint32_t apex(uint32_t h) const { return faces_[h / 3][(h % 3 + 2) % 3]; }

  void join(uint32_t h, uint32_t g) { partner_[h] = g, partner_[g] = h; }
  // Unjoins h from its partner; returns whether it had one.
  bool cut(uint32_t h) {
    const uint32_t g = partner_[h];
    if (g == kNone) return false;
    partner_[h] = partner_[g] = kNone;
    return true;
  }

  // Step 1: the joins, edge by edge.
  void joinEdges() {
    std::vector<std::pair<uint64_t, uint32_t>> half(partner_.size());
    for (uint32_t h = 0; h < half.size(); ++h) half[h] = {edgeKey(from(h), to(h)), h};
    std::sort(half.begin(), half.end());
    std::vector<uint32_t> group;
    for (size_t i = 0; i < half.size();) {
      size_t j = i + 1;
      while (j < half.size() && half[j].first == half[i].first) ++j;
      if (j - i == 2) {
        join(half[i].second, half[i + 1].second);
      } else if (j - i > 2) {
        group.clear();
        for (size_t k = i; k < j; ++k) group.push_back(half[k].second);
        joinSheets(group);
      }
      i = j;
    }
  }

  // The faces of a non-manifold edge, by their angle around it: a face running a -> b
  // (a the smaller index) faces towards increasing angle. Angular neighbours facing
  // away from the wedge between them bound a solid's inside and pair first; those left
  // pair with their next one left if they run opposite ways; the rest stand alone.
  void joinSheets(const std::vector<uint32_t>& group) {
    ++rep_.nonManifoldEdges;
    const uint32_t a = std::min(from(group[0]), to(group[0])), b = std::max(from(group[0]), to(group[0]));
    const std::vector<Vec3>& p = mesh_.positions;
    const Vec3 axis = (p[b] - p[a]).normalized();
    auto across = [&](uint32_t h) {
      const Vec3 u = p[apex(h)] - p[a];
      return Vec3(u - u.dot(axis) * axis);
    };
    const Vec3 x = across(group[0]).normalized(), y = axis.cross(x);
    struct Sheet {
      double angle;
      uint32_t h;
      bool forward;  // runs a -> b
    };
    std::vector<Sheet> sheets;
    for (uint32_t h : group) {
      const Vec3 u = across(h);
      sheets.push_back({std::atan2(u.dot(y), u.dot(x)), h, from(h) == a});
    }
    std::sort(sheets.begin(), sheets.end(),
              [](const Sheet& s, const Sheet& t) { return s.angle != t.angle ? s.angle < t.angle : s.h < t.h; });
    const size_t n = sheets.size();
    std::vector<uint8_t> paired(n, 0);
    for (size_t i = 0; i < n; ++i) {
      const size_t k = (i + 1) % n;
      if (!paired[i] && !paired[k] && !sheets[i].forward && sheets[k].forward) {
        join(sheets[i].h, sheets[k].h);
        paired[i] = paired[k] = 1;
      }
    }
    std::vector<size_t> left;
    for (size_t i = 0; i < n; ++i)
      if (!paired[i]) left.push_back(i);
    for (size_t i = 0; i + 1 < left.size(); ++i)
      if (sheets[left[i]].forward != sheets[left[i + 1]].forward) {
        join(sheets[left[i]].h, sheets[left[i + 1]].h);
        paired[left[i]] = paired[left[i + 1]] = 1;
        ++i;
      }
    for (size_t i = 0; i < n; ++i) rep_.separatedFaces += !paired[i];
  }

  // Step 2: orientation spread over the joins from one seed per component; a join whose
  // faces disagree is cut. Each component then takes the orientation most of its faces
  // had.
  void orient() {
    flip_.assign(faces_.size(), -1);
    std::vector<uint32_t> queue;
    for (uint32_t seed = 0; seed < faces_.size(); ++seed) {
      if (flip_[seed] >= 0) continue;
      flip_[seed] = 0;
      queue.assign(1, seed);
      for (size_t qi = 0; qi < queue.size(); ++qi)
        for (uint32_t h = 3 * queue[qi]; h < 3 * queue[qi] + 3; ++h) agree(h, &queue);
      size_t flipped = 0;
      for (uint32_t f : queue) flipped += flip_[f];
      if (2 * flipped > queue.size())
        for (uint32_t f : queue) flip_[f] ^= 1;
    }
  }

  // h's face and its partner's must run the edge opposite ways once both are turned.
  void agree(uint32_t h, std::vector<uint32_t>* queue) {
    const uint32_t g = partner_[h];
    if (g == kNone) return;
    const int8_t want = int8_t(flip_[h / 3] ^ (from(g) == from(h) ? 1 : 0));
    if (flip_[g / 3] < 0) {
      flip_[g / 3] = want;
      queue->push_back(g / 3);
    } else if (flip_[g / 3] != want) {
      cut(h);
      ++rep_.orientationCuts;
    }
  }

  // Step 3: corners of one vertex joined across its edges form a fan; the first fan
  // (in face order) keeps the vertex, each other one gets a copy.
  void splitFans() {
    DisjointSets fans(partner_.size());
    for (uint32_t h = 0; h < partner_.size(); ++h) {
      const uint32_t g = partner_[h];
      if (g == kNone || g < h) continue;
      const bool same = from(g) == from(h);
      fans.unite(h, same ? g : nextOf(g));
      fans.unite(nextOf(h), same ? nextOf(g) : g);
    }
    const uint32_t V = uint32_t(mesh_.positions.size());
    std::vector<uint32_t> fanVertex(partner_.size(), kNone);
    std::vector<uint8_t> taken(V, 0);
    copies_.clear();
    for (uint32_t c = 0; c < partner_.size(); ++c) {
      uint32_t& v = fanVertex[fans.find(c)];
      if (v == kNone) {
        const uint32_t original = from(c);
        if (!taken[original]) {
          taken[original] = 1;
          v = original;
        } else {
          v = V + uint32_t(copies_.size());
          copies_.push_back(original);
        }
      }
      cornerVertex_[c] = v;
    }
  }

  // Half-edges that end up on one edge without being joined: a sheet reaching the edge
  // through a fan that closes around elsewhere. All but the first (with its partner)
  // are cut free at the first's start: their faces' other edges there are unjoined.
  // Returns whether any was.
  bool cutSharedSheets() {
    std::vector<std::pair<uint64_t, uint32_t>> half(partner_.size());
    for (uint32_t h = 0; h < half.size(); ++h) half[h] = {edgeKey(cornerVertex_[h], cornerVertex_[nextOf(h)]), h};
    std::sort(half.begin(), half.end());
    bool any = false;
    for (size_t i = 0; i < half.size();) {
      size_t j = i + 1;
      while (j < half.size() && half[j].first == half[i].first) ++j;
      const uint32_t kept = half[i].second, w = cornerVertex_[kept];
      std::vector<uint32_t> loose;  // half-edges on the edge beside kept and its partner
      for (size_t k = i + 1; k < j; ++k)
        if (half[k].second != partner_[kept]) loose.push_back(half[k].second);
      for (uint32_t h : loose) {
        const uint32_t corner = cornerVertex_[h] == w ? h : nextOf(h);
        if (cut(corner == h ? prevOf(h) : corner)) ++rep_.sheetCuts, any = true;
      }
      i = j;
    }
    return any;
  }

  void apply() {
    std::vector<uint8_t> split(mesh_.positions.size(), 0);
    for (uint32_t v : copies_) {
      rep_.splitVertices += !split[v];
      split[v] = 1;
      mesh_.positions.push_back(mesh_.positions[v]);
    }
    rep_.addedVertices = copies_.size();
    for (uint32_t f = 0; f < faces_.size(); ++f) {
      Triangle& t = faces_[f];
      for (uint32_t k = 0; k < 3; ++k) t[k] = cornerVertex_[3 * f + k];
      if (flip_[f] == 1) {
        std::swap(t[1], t[2]);
        ++rep_.reorientedFaces;
      }
    }
  }

  TriMesh& mesh_;
  std::vector<Triangle>& faces_;
  std::vector<uint32_t> partner_;       // per half-edge: the half-edge joined to it, or kNone
  std::vector<int8_t> flip_;            // per face: 1 turned, 0 kept
  std::vector<uint32_t> cornerVertex_;  // per corner: its vertex after the split
  std::vector<uint32_t> copies_;        // per added vertex: the vertex it copies
  ManifoldRepair rep_;
};

}  // namespace

ManifoldRepair repairManifold(TriMesh* mesh) { return Repairer(mesh).run(); }

}  // namespace patchwave::remeshing
