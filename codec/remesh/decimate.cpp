// Base mesh by half-edge collapses ordered by quadric error (Garland-Heckbert planes,
// boundary planes perpendicular to the boundary faces), each vertex moving onto a
// neighbour so that every base vertex is an input vertex and lies on the surface
// (what an interpolating Butterfly scheme needs). A collapse is refused when it would
// change topology (link condition, boundary rules, valence), fold a face over (against
// the face it replaces or the input normals at its corners) or make a sliver; the cost
// is divided by the worst new face's shape quality so that the base stays well shaped.
// Faces the input itself has folded over (scan crumples) are collapsed away first: left
// in the base, every face subdivided from them would face against the surface. An
// interior vertex of valence 3 that every such test refuses (a spike) still goes, into
// the triangle of its neighbours.
#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>

#include <Eigen/Dense>

#include "core/edge_key.h"
#include "remesh/remesh_internal.h"

namespace patchwave::remeshing {

namespace {

using Quadric = Eigen::Matrix4d;

// The bounded decimation's bound grows by this factor whenever no collapse is left within it.
constexpr double kBoundGrowth = 1.5;

// 4 sqrt(3) area / sum of squared edge lengths: 1 for equilateral, 0 for degenerate.
double shapeQuality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  if (!(l > 0)) return 0;
  return 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() / l;
}

void addPlane(Quadric& q, const Vec3& n, const Vec3& p, double weight) {
  const Eigen::Vector4d plane(n.x(), n.y(), n.z(), -n.dot(p));
  q += weight * plane * plane.transpose();
}

double evaluate(const Quadric& q, const Vec3& p) {
  const Eigen::Vector4d h(p.x(), p.y(), p.z(), 1.0);
  return std::max(0.0, h.dot(q * h));
}

class Decimator {
 public:
  Decimator(const TriMesh& mesh, const CreaseChains& creases, bool parametrize, double errorBound)
      : faces_(mesh.triangles),
        param_(mesh.positions.size()),
        parametrize_(parametrize),
        bounded_(parametrize && errorBound > 0),
        bound2_(errorBound * errorBound) {
    const Box3 box = boundingBox(mesh.positions);
    const double scale = box.diagonal() > 0 ? 1.0 / box.diagonal() : 1.0;
    const Vec3 centre = 0.5 * (box.min + box.max);
    pos_.reserve(mesh.positions.size());
    for (const Vec3& p : mesh.positions) pos_.push_back((p - centre) * scale);
    normals_ = smoothVertexNormals(mesh);
    const size_t n = pos_.size();
    vf_.assign(n, {});
    for (uint32_t f = 0; f < faces_.size(); ++f)
      for (uint32_t v : faces_[f]) vf_[v].push_back(f);
    alive_.assign(faces_.size(), 1);
    aliveFaces_ = faces_.size();
    stamp_.assign(n, 0);

    // Boundary loops: the boundary half-edges a -> b (face order) chain into loops.
    std::unordered_map<uint64_t, int> edgeUse;
    for (const Triangle& t : faces_)
      for (int k = 0; k < 3; ++k) ++edgeUse[edgeKey(t[k], t[(k + 1) % 3])];
    std::vector<uint32_t> next(n, kNone);
    boundary_.assign(n, 0);
    quadric_.assign(n, Quadric::Zero());
    for (const Triangle& t : faces_) {
      const Vec3 a = pos_[t[0]], b = pos_[t[1]], c = pos_[t[2]];
      Vec3 nrm = (b - a).cross(c - a);
      const double area2 = nrm.norm();
      if (area2 > 0) {
        nrm /= area2;
        for (uint32_t v : t) addPlane(quadric_[v], nrm, a, 1.0);
      }
      for (int k = 0; k < 3; ++k) {
        const uint32_t u = t[k], w = t[(k + 1) % 3];
        if (edgeUse[edgeKey(u, w)] != 1) continue;
        next[u] = w;
        boundary_[u] = boundary_[w] = 1;
        // A plane through the boundary edge, perpendicular to its face: keeps the
        // boundary curve where it is.
        if (area2 > 0) {
          Vec3 side = (pos_[w] - pos_[u]).cross(nrm);
          if (side.norm() > 0) {
            side.normalize();
            addPlane(quadric_[u], side, pos_[u], kBoundaryWeight);
            addPlane(quadric_[w], side, pos_[u], kBoundaryWeight);
          }
        }
      }
    }
    loop_.assign(n, -1);
    for (uint32_t v = 0; v < n; ++v) {
      if (!boundary_[v] || loop_[v] >= 0) continue;
      const int id = int(loopSize_.size());
      size_t count = 0;
      for (uint32_t w = v; w != kNone && loop_[w] < 0; w = next[w]) loop_[w] = id, ++count;
      loopSize_.push_back(count);
    }
    addCreases(creases);
  }

  // Collapses down to each of `targets` (decreasing) in turn, `atTarget(i)` hearing when
  // target i is reached or nothing more collapses.
  // `progress`: the share of the collapses down to the last target made.
  template <class AtTarget>
  void run(const std::vector<size_t>& targets, AtTarget atTarget, const FractionSink& progress) {
    size_t next = 0;
    auto reached = [&] {
      while (next < targets.size() && aliveFaces_ <= targets[next]) atTarget(next++);
      return next == targets.size();
    };
    Heap heap;
    pushAll(&heap);
    const size_t startFaces = aliveFaces_, last = targets.empty() ? aliveFaces_ : targets.back();
    const double collapses = double(startFaces > last ? startFaces - last : 1);
    for (;;) {
      while (!reached() && !heap.empty()) {
        if (progress) progress(double(startFaces - aliveFaces_) / collapses);
        collapseTop(&heap);
      }
      // Bounded error: collapses that would move an input point farther than the bound
      // from the base were refused; with none left, the bound grows and the rest are
      // judged again, so the base misses no part of the input by much more than it must.
      if (reached() || !bounded_) break;
      bound2_ *= kBoundGrowth * kBoundGrowth;
      if (bound2_ > 1) bounded_ = false;  // beyond the diagonal: every collapse may go
      pushAll(&heap);
    }
    while (next < targets.size()) atTarget(next++);  // as far as collapses went
  }

  using Entry = std::pair<double, std::pair<uint32_t, uint32_t>>;  // cost, (vertex, stamp)
  using Heap = std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>>;

  // Every vertex's best collapse, judged anew (stamped: entries made before are stale).
  void pushAll(Heap* heap) {
    for (uint32_t u = 0; u < pos_.size(); ++u) {
      if (vf_[u].empty()) continue;
      const Candidate c = best(u);
      if (c.target != kNone) heap->push({c.cost, {u, ++stamp_[u]}});
    }
  }

  // The cheapest collapse, if it still holds; then its neighbours' are judged again.
  void collapseTop(Heap* heap) {
    const Entry top = heap->top();
    heap->pop();
    const uint32_t u = top.second.first;
    if (vf_[u].empty() || top.second.second != stamp_[u]) return;
    // Neighbours of the target may have changed without u's stamp: re-check.
    const Candidate c = best(u);
    if (c.target == kNone) return;
    if (c.cost > top.first * (1 + 1e-9) + 1e-300) {
      heap->push({c.cost, {u, ++stamp_[u]}});
      return;
    }
    collapse(u, c.target);
    // Everything whose ring changed: the target and its neighbours.
    ring(c.target, &scratch_);
    std::vector<uint32_t> touched = scratch_;
    touched.push_back(c.target);
    for (uint32_t w : touched) {
      ++stamp_[w];
      const Candidate cw = best(w);
      if (cw.target != kNone) heap->push({cw.cost, {w, stamp_[w]}});
    }
  }

  BaseMesh result() const {
    BaseMesh base;
    base.creases.reserve(creaseEdges_.size());
    std::vector<uint32_t> index(pos_.size(), kNone);
    for (uint32_t f = 0; f < faces_.size(); ++f) {
      if (!alive_[f]) continue;
      Triangle t = faces_[f];
      for (uint32_t& v : t) {
        if (index[v] == kNone) {
          index[v] = uint32_t(base.inputVertex.size());
          base.inputVertex.push_back(v);
        }
        v = index[v];
      }
      base.faces.push_back(t);
    }
    // A crease span whose base edge lies on the base's boundary (a chain between two
    // boundary vertices, the boundary edge between them its only base edge left) stays a
    // boundary curve: the codec predicts boundaries by the curve rule already, and refuses
    // creases there (lion.off, b9_mesh.off, elephant-with-holes.off failed so).
    std::unordered_map<uint64_t, int> uses;
    for (const Triangle& t : base.faces)
      for (int k = 0; k < 3; ++k) ++uses[edgeKey(t[k], t[(k + 1) % 3])];
    for (const auto& [key, span] : creaseEdges_) {
      CreaseSpan s = span;
      s.a = index[s.a];
      s.b = index[s.b];
      const auto it = uses.find(edgeKey(s.a, s.b));
      if (it != uses.end() && it->second == 1) continue;
      base.creases.push_back(s);
    }
    // In a fixed order: the map's is not.
    std::sort(base.creases.begin(), base.creases.end(), [](const CreaseSpan& x, const CreaseSpan& y) {
      return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
    });
    // Every input vertex on the base: removed ones where the parametrization put them,
    // base vertices at a corner of one of their faces.
    std::vector<uint32_t> baseFace(faces_.size(), kNone);
    for (uint32_t f = 0, n = 0; f < faces_.size(); ++f)
      if (alive_[f]) baseFace[f] = n++;
    if (parametrize_) base.param.resize(pos_.size());
    for (uint32_t i = 0; i < base.param.size(); ++i) {
      const SurfacePoint& s = param_.point(i);
      if (s.face != kNone) {
        base.param[i] = {baseFace[s.face], s.b};
        continue;
      }
      if (vf_[i].empty()) continue;  // unreferenced (cannot happen on clean input)
      const uint32_t f = vf_[i][0];
      const Triangle& t = faces_[f];
      base.param[i] = {baseFace[f], {t[0] == i ? 1.0 : 0.0, t[1] == i ? 1.0 : 0.0}};
    }
    return base;
  }

 private:
  // Boundary planes weigh 100 interior ones: a boundary loop with few base vertices
  // leaves its curve's sideways bends to the details, which lie in the tangent plane
  // there (bunny: 88.2 % normal share with 10, 92.2 % with 100, and 82.95 dB).
  static constexpr double kBoundaryWeight = 100.0;
  static constexpr double kMinQuality = 0.03;         // refuse new faces worse than this
  static constexpr double kMinNormalTurn = 0.2;       // cos of the largest turn of a face
  static constexpr double kMinInputAgreement = 0.05;  // cos against the input normals

  struct Candidate {
    double cost = 0;
    uint32_t target = kNone;
  };

  // The input's smoothed normal is no reference on a crease, where it averages both sides.
  bool onCrease(uint32_t v) const { return !crease_.empty() && crease_[v] != kSmooth; }

  // Facing against the input's smoothed normals at its corners off creases (a face whose
  // corners all lie on creases has no such reference: not folded).
  bool folded(const Triangle& t) const {
    const Vec3 n = (pos_[t[1]] - pos_[t[0]]).cross(pos_[t[2]] - pos_[t[0]]);
    Vec3 reference = Vec3::Zero();
    for (const uint32_t c : t)
      if (!onCrease(c)) reference += normals_[c];
    return reference.squaredNorm() > 0 && !(n.dot(reference) > 0);
  }

  void ring(uint32_t v, std::vector<uint32_t>* out) const {
    out->clear();
    for (uint32_t f : vf_[v])
      for (uint32_t w : faces_[f])
        if (w != v && std::find(out->begin(), out->end(), w) == out->end()) out->push_back(w);
  }

  // Crease vertices: 0 smooth, 1 inside a chain, 2 a corner.
  enum : uint8_t { kSmooth = 0, kOnChain = 1, kCorner = 2 };

  // The crease edges, their planes (as boundaries have: through the edge, perpendicular
  // to each face) and each vertex's role.
  void addCreases(const CreaseChains& creases) {
    crease_.assign(pos_.size(), kSmooth);
    chainSize_.clear();
    chainClosed_ = creases.closed;
    for (size_t c = 0; c < creases.chains.size(); ++c)
      chainSize_.push_back(creases.chains[c].size() - creases.closed[c]);
    creaseAdjacent_.assign(pos_.size(), {});
    for (const CreaseSpan& span : creases.inputEdges()) {
      creaseEdges_[edgeKey(span.a, span.b)] = span;
      creaseAdjacent_[span.a].push_back(span.b);
      creaseAdjacent_[span.b].push_back(span.a);
      for (const uint32_t v : {span.a, span.b}) crease_[v] = creases.corner[v] ? kCorner : kOnChain;
      for (const uint32_t f : vf_[span.a]) {
        const Triangle& t = faces_[f];
        if (std::find(t.begin(), t.end(), span.b) == t.end()) continue;
        Vec3 nrm = (pos_[t[1]] - pos_[t[0]]).cross(pos_[t[2]] - pos_[t[0]]);
        Vec3 side = (pos_[span.b] - pos_[span.a]).cross(nrm);
        if (!(side.norm() > 0)) continue;
        side.normalize();
        addPlane(quadric_[span.a], side, pos_[span.a], kBoundaryWeight);
        addPlane(quadric_[span.b], side, pos_[span.a], kBoundaryWeight);
      }
    }
  }

  // Creases allow u onto v: smooth vertices go anywhere, a chain's vertices along their
  // chain only (a closed chain keeping three), corners nowhere.
  bool creaseAllows(uint32_t u, uint32_t v) const {
    if (crease_.empty() || crease_[u] == kSmooth) return true;
    if (crease_[u] == kCorner) return false;
    auto it = creaseEdges_.find(edgeKey(u, v));
    // A closed chain keeps three vertices, an open one its two corners.
    if (it == creaseEdges_.end() || chainSize_[it->second.chain] <= (chainClosed_[it->second.chain] ? 3u : 2u))
      return false;
    // The merged edge (v, w) must not be a crease edge already (a triangle of creases).
    const std::vector<uint32_t>& around = creaseAdjacent_[u];
    const uint32_t w = around[0] == v ? around[1] : around[0];
    return creaseEdges_.find(edgeKey(v, w)) == creaseEdges_.end();
  }

  // Collapsing chain vertex u onto v: its two crease edges (u, v) and (u, w) become one,
  // (v, w), whose arc length runs on from v's without a jump (a closed chain's wrap).
  void mergeCreases(uint32_t u, uint32_t v) {
    const std::vector<uint32_t>& around = creaseAdjacent_[u];  // v and w
    const uint32_t w = around[0] == v ? around[1] : around[0];
    auto uv = creaseEdges_.find(edgeKey(u, v)), uw = creaseEdges_.find(edgeKey(u, w));
    const CreaseSpan a = uv->second, b = uw->second;
    creaseEdges_.erase(uv);
    creaseEdges_.erase(uw);
    const double sv = a.a == v ? a.s0 : a.s1, suA = a.a == u ? a.s0 : a.s1;
    const double suB = b.a == u ? b.s0 : b.s1, sw = b.a == u ? b.s1 : b.s0;
    creaseEdges_[edgeKey(v, w)] = {v, w, a.chain, sv, sw + (suA - suB)};
    for (const uint32_t x : {v, w})
      std::replace(creaseAdjacent_[x].begin(), creaseAdjacent_[x].end(), u, v == x ? w : v);
    creaseAdjacent_[u].clear();
    --chainSize_[a.chain];
  }

  // Cost of collapsing u onto v, or a negative value when the collapse is not allowed.
  double collapseCost(uint32_t u, uint32_t v, const std::vector<uint32_t>& ringU, const FlatRing& flat) {
    if (!creaseAllows(u, v)) return -1;
    // The parametrization must carry every point into the new fan: it may not fold.
    if (parametrize_ && !flatFanValid(flat, v)) return -1;
    uint32_t shared[2];
    int sharedCount = 0;
    uint32_t opposite[2];
    for (uint32_t f : vf_[u]) {
      const Triangle& t = faces_[f];
      if (t[0] != v && t[1] != v && t[2] != v) continue;
      if (sharedCount == 2) return -1;  // not manifold (cannot happen on clean input)
      shared[sharedCount] = f;
      for (uint32_t w : t)
        if (w != u && w != v) opposite[sharedCount] = w;
      ++sharedCount;
    }
    (void)shared;
    if (sharedCount == 0) return -1;
    const bool edgeOnBoundary = sharedCount == 1;
    if (boundary_[u]) {
      if (!boundary_[v] || !edgeOnBoundary) return -1;
      if (loopSize_[loop_[u]] <= 3) return -1;
    } else if (edgeOnBoundary) {
      return -1;
    }
    // Link condition: the common neighbours are exactly the opposite vertices.
    ring(v, &ringV_);
    int common = 0;
    for (uint32_t w : ringU)
      if (std::find(ringV_.begin(), ringV_.end(), w) != ringV_.end()) {
        bool isOpposite = false;
        for (int i = 0; i < sharedCount; ++i) isOpposite |= opposite[i] == w;
        if (!isOpposite) return -1;
        ++common;
      }
    if (common != sharedCount) return -1;
    // Valences stay >= 3 inside (>= 2 on the boundary, one face).
    for (int i = 0; i < sharedCount; ++i) {
      const uint32_t w = opposite[i];
      if (vf_[w].size() < (boundary_[w] ? 2u : 4u)) return -1;
    }
    const size_t facesOfV = vf_[v].size() + vf_[u].size() - 2 * size_t(sharedCount);
    if (facesOfV < (boundary_[v] ? 1u : 3u)) return -1;

    // Geometry of the faces that move. A collapse that removes or moves a face folded
    // against the input's smoothed normals (a fold of the scan itself, where those
    // normals are unreliable too) is judged by the corners' sum only.
    bool repairs = false;
    for (uint32_t f : vf_[u]) repairs |= folded(faces_[f]);
    double worstQuality = 1.0, oldWorst = 1.0;
    for (uint32_t f : vf_[u]) {
      const Triangle& t = faces_[f];
      if (t[0] == v || t[1] == v || t[2] == v) continue;
      Vec3 p[3], q[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = pos_[t[k]];
        q[k] = t[k] == u ? pos_[v] : p[k];
      }
      const Vec3 oldN = (p[1] - p[0]).cross(p[2] - p[0]);
      Vec3 newN = (q[1] - q[0]).cross(q[2] - q[0]);
      const double len = newN.norm();
      if (!(len > 1e-14)) return -1;
      newN /= len;
      const double oldLen = oldN.norm();
      // A face that already faces against the input's (smoothed) normals, a fold of the
      // scan itself, may turn as far as it likes: turning it round is the repair.
      if (!folded(t) && oldLen > 0 && newN.dot(oldN) < kMinNormalTurn * oldLen) return -1;
      Vec3 cornerSum = Vec3::Zero();
      for (int k = 0; k < 3; ++k) {
        const uint32_t c = t[k] == u ? v : t[k];
        if (onCrease(c)) continue;
        cornerSum += normals_[c];
        if (!repairs && newN.dot(normals_[c]) < kMinInputAgreement) return -1;
      }
      if (repairs && cornerSum.squaredNorm() > 0 && !(newN.dot(cornerSum) > kMinInputAgreement * cornerSum.norm()))
        return -1;
      const double quality = shapeQuality(q[0], q[1], q[2]);
      worstQuality = std::min(worstQuality, quality);
      oldWorst = std::min(oldWorst, shapeQuality(p[0], p[1], p[2]));
    }
    if (worstQuality < kMinQuality && worstQuality < oldWorst) return -1;
    // The fold repairs above go whatever they move.
    if (bounded_ && !repairs && param_.collapseError(u, v, flat, faces_, pos_) > bound2_) return -1;
    const double error = evaluate(quadric_[u] + quadric_[v], pos_[v]);
    const double length2 = (pos_[u] - pos_[v]).squaredNorm();
    const double cost = (error + 1e-2 * length2) / std::max(worstQuality, 0.05);
    // Undoing a fold goes first, so that it is done even when the target is met early.
    return repairs ? 1e-9 * cost : cost;
  }

  // An interior vertex of valence 3 that no collapse may remove (a spike, or the tip of
  // a crumple whose input normals refuse every new face) leaves the triangle of its
  // neighbours, which has only to face the way its three faces did together: left in
  // the base, its tiny fan is folded at every level.
  double spikeCost(uint32_t u, uint32_t v, const std::vector<uint32_t>& ringU) {
    if (boundary_[u] || vf_[u].size() != 3 || ringU.size() != 3) return -1;
    if (!crease_.empty() && crease_[u] != kSmooth) return -1;
    for (uint32_t w : ringU)
      if (w != v && vf_[w].size() < 4u) return -1;
    Vec3 fan = Vec3::Zero();
    for (uint32_t f : vf_[u]) {
      const Triangle& t = faces_[f];
      fan += (pos_[t[1]] - pos_[t[0]]).cross(pos_[t[2]] - pos_[t[0]]);
    }
    for (uint32_t f : vf_[u]) {
      const Triangle& t = faces_[f];
      if (t[0] == v || t[1] == v || t[2] == v) continue;
      Vec3 q[3];
      for (int k = 0; k < 3; ++k) q[k] = t[k] == u ? pos_[v] : pos_[t[k]];
      const Vec3 n = (q[1] - q[0]).cross(q[2] - q[0]);
      if (!(n.dot(fan) > kMinNormalTurn * n.norm() * fan.norm())) return -1;
    }
    return evaluate(quadric_[u] + quadric_[v], pos_[v]) + 1e-2 * (pos_[u] - pos_[v]).squaredNorm();
  }

  Candidate best(uint32_t u) {
    Candidate c;
    if (vf_[u].empty()) return c;
    std::vector<uint32_t> ringU;
    ring(u, &ringU);
    const FlatRing flat = parametrize_ ? flattenRing(u, pos_, faces_, vf_[u]) : FlatRing{};
    for (uint32_t v : ringU) {
      const double cost = collapseCost(u, v, ringU, flat);
      if (cost >= 0 && (c.target == kNone || cost < c.cost)) c = {cost, v};
    }
    if (c.target == kNone)
      for (uint32_t v : ringU) {
        const double cost = spikeCost(u, v, ringU);
        if (cost >= 0 && (c.target == kNone || cost < c.cost)) c = {cost, v};
      }
    return c;
  }

  void collapse(uint32_t u, uint32_t v) {
    if (parametrize_) param_.collapse(u, v, flattenRing(u, pos_, faces_, vf_[u]), faces_);
    const bool alongBoundary = boundary_[u];
    std::vector<uint32_t> faces = vf_[u];
    for (uint32_t f : faces) {
      Triangle& t = faces_[f];
      if (t[0] == v || t[1] == v || t[2] == v) {
        alive_[f] = 0;
        --aliveFaces_;
        for (uint32_t w : t) {
          if (w == u) continue;
          auto& list = vf_[w];
          list.erase(std::find(list.begin(), list.end(), f));
        }
      } else {
        for (uint32_t& w : t)
          if (w == u) w = v;
        vf_[v].push_back(f);
      }
    }
    vf_[u].clear();
    quadric_[v] += quadric_[u];
    if (alongBoundary) --loopSize_[loop_[u]];
    if (!crease_.empty() && crease_[u] == kOnChain) mergeCreases(u, v);
  }

  std::vector<Vec3> pos_, normals_;
  std::vector<Triangle> faces_;
  std::vector<std::vector<uint32_t>> vf_;
  std::vector<uint8_t> alive_, boundary_;
  std::vector<int> loop_;
  std::vector<size_t> loopSize_;
  std::vector<Quadric> quadric_;
  std::vector<uint32_t> stamp_;
  std::vector<uint32_t> scratch_, ringV_;
  size_t aliveFaces_ = 0;
  std::vector<uint8_t> crease_;  // per vertex: kSmooth, kOnChain, kCorner
  std::unordered_map<uint64_t, CreaseSpan> creaseEdges_;
  std::vector<std::vector<uint32_t>> creaseAdjacent_;  // per vertex, its crease neighbours
  std::vector<size_t> chainSize_;                      // vertices left on each chain
  std::vector<uint8_t> chainClosed_;
  Parametrization param_;
  bool parametrize_ = true;
  bool bounded_ = false;  // collapses bounded by bound2_ (errorBound > 0, with the parametrization)
  double bound2_ = 0;     // squared, in units of the diagonal (pos_)
};

}  // namespace

BaseMesh decimate(const TriMesh& mesh, size_t targetFaces, const CreaseChains& creases, bool parametrize,
                  const FractionSink& progress, double errorBound) {
  return decimate(mesh, std::vector<size_t>{targetFaces}, creases, parametrize, progress, errorBound)[0];
}

std::vector<BaseMesh> decimate(const TriMesh& mesh, const std::vector<size_t>& targetFaces, const CreaseChains& creases,
                               bool parametrize, const FractionSink& progress, double errorBound) {
  std::vector<size_t> order(targetFaces.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return targetFaces[a] > targetFaces[b]; });
  std::vector<size_t> decreasing;
  for (const size_t i : order) decreasing.push_back(targetFaces[i]);
  std::vector<BaseMesh> bases(targetFaces.size());
  Decimator d(mesh, creases, parametrize, errorBound);
  d.run(
      decreasing, [&](size_t i) { bases[order[i]] = d.result(); }, progress);
  return bases;
}

}  // namespace patchwave::remeshing
