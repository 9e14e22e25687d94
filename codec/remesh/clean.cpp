// Cleaning before remeshing: repairs that cannot change the surface (welding exact
// duplicates, dropping faces with a repeated vertex, duplicate faces, unreferenced
// vertices, specks of a few faces beside the real surface, inconsistent orientation) are
// made and reported; non-manifold connectivity is refused, because which sheet a
// non-manifold edge belongs to is a guess.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>
#include <unordered_map>

#include "core/disjoint_sets.h"
#include "core/edge_key.h"
#include "patchwave/remesh.h"

namespace patchwave {

namespace {

struct PositionKey {
  uint64_t bits[3];
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};
struct PositionHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (uint64_t b : k.bits) h = (h ^ b) * 1099511628211ull, h ^= h >> 29;
    return size_t(h);
  }
};

PositionKey keyOf(const Vec3& p) {
  PositionKey k;
  for (int i = 0; i < 3; ++i) {
    const double v = p[i] == 0.0 ? 0.0 : p[i];  // -0 welds with +0
    std::memcpy(&k.bits[i], &v, sizeof(double));
  }
  return k;
}

std::string plural(size_t n, const char* word) {
  std::string w = word;
  if (n != 1)
    w = w.size() > 5 && w.compare(w.size() - 6, 6, "vertex") == 0 ? w.substr(0, w.size() - 2) + "ices" : w + "s";
  return std::to_string(n) + " " + w;
}

// Refuses what no repair can mend: no faces or vertices, an index out of range, a
// coordinate that is not finite.
Status checkInput(const TriMesh& input) {
  if (input.triangles.empty() || input.positions.empty())
    return InvalidArgument("empty mesh (" + std::to_string(input.positions.size()) + " vertices, " +
                           std::to_string(input.triangles.size()) + " faces): nothing to remesh");
  const size_t n = input.positions.size();
  for (size_t f = 0; f < input.triangles.size(); ++f)
    for (uint32_t v : input.triangles[f])
      if (v >= n)
        return FormatError("face " + std::to_string(f) + " names vertex " + std::to_string(v) + " of " +
                           std::to_string(n));
  for (size_t v = 0; v < n; ++v)
    if (!input.positions[v].allFinite())
      return FormatError("vertex " + std::to_string(v) + " has a coordinate that is not finite");
  return Status::Ok();
}

// Per input vertex, the first vertex at its exact position.
std::vector<uint32_t> weldVertices(const std::vector<Vec3>& positions, CleanReport* rep) {
  const size_t n = positions.size();
  std::vector<uint32_t> weld(n);
  std::unordered_map<PositionKey, uint32_t, PositionHash> first;
  first.reserve(n * 2);
  for (size_t v = 0; v < n; ++v) {
    auto [it, inserted] = first.emplace(keyOf(positions[v]), uint32_t(v));
    weld[v] = it->second;
    if (!inserted) ++rep->weldedVertices;
  }
  return weld;
}

// The welded faces with three distinct vertices, once each (orientation-independent).
std::vector<Triangle> distinctFaces(const std::vector<Triangle>& triangles, const std::vector<uint32_t>& weld,
                                    CleanReport* rep) {
  std::vector<Triangle> faces;
  faces.reserve(triangles.size());
  std::unordered_map<uint64_t, std::vector<uint32_t>> byMinEdge;  // key of two smallest
  for (const Triangle& t0 : triangles) {
    const Triangle t = {weld[t0[0]], weld[t0[1]], weld[t0[2]]};
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      ++rep->degenerateFaces;
      continue;
    }
    std::array<uint32_t, 3> s = t;
    std::sort(s.begin(), s.end());
    auto& bucket = byMinEdge[edgeKey(s[0], s[1])];
    bool duplicate = false;
    for (uint32_t g : bucket) {
      std::array<uint32_t, 3> o = faces[g];
      std::sort(o.begin(), o.end());
      if (o == s) duplicate = true;
    }
    if (duplicate) {
      ++rep->duplicateFaces;
      continue;
    }
    bucket.push_back(uint32_t(faces.size()));
    faces.push_back(t);
  }
  return faces;
}

// Components through shared vertices (of `n`); specks beside a larger component go.
void dropTinyComponents(size_t n, const CleanOptions& options, std::vector<Triangle>* faces, CleanReport* rep) {
  DisjointSets components(n);
  for (const Triangle& t : *faces) {
    components.unite(t[1], t[0]);
    components.unite(t[2], t[0]);
  }
  std::unordered_map<uint32_t, size_t> facesOf;
  for (const Triangle& t : *faces) ++facesOf[components.find(t[0])];
  size_t largest = 0;
  for (auto& [root, count] : facesOf) largest = std::max(largest, count);
  if (largest <= options.tinyComponentFaces) return;
  std::vector<Triangle> kept;
  kept.reserve(faces->size());
  for (const Triangle& t : *faces) {
    if (facesOf[components.find(t[0])] > options.tinyComponentFaces)
      kept.push_back(t);
    else
      ++rep->droppedComponentFaces;
  }
  for (auto& [root, count] : facesOf) rep->droppedComponents += count <= options.tinyComponentFaces;
  faces->swap(kept);
}

// The mesh of `faces` over the referenced vertices only, in their first order.
TriMesh compact(const std::vector<Vec3>& positions, std::vector<Triangle> faces, CleanReport* rep) {
  TriMesh out;
  std::vector<uint32_t> newIndex(positions.size(), kNone);
  for (Triangle& t : faces)
    for (uint32_t& v : t) {
      if (newIndex[v] == kNone) {
        newIndex[v] = uint32_t(out.positions.size());
        out.positions.push_back(positions[v]);
      }
      v = newIndex[v];
    }
  rep->unreferencedVertices = positions.size() - rep->weldedVertices - out.positions.size();
  out.triangles = std::move(faces);
  return out;
}

// Per edge (edgeKey), its first two faces and how many it has.
using EdgeFaces = std::unordered_map<uint64_t, std::array<uint32_t, 3>>;

EdgeFaces edgeFacesOf(const TriMesh& mesh) {
  EdgeFaces edgeFaces;
  edgeFaces.reserve(mesh.triangles.size() * 2);
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      auto& e =
          edgeFaces.try_emplace(edgeKey(t[k], t[(k + 1) % 3]), std::array<uint32_t, 3>{kNone, kNone, 0}).first->second;
      if (e[2] < 2) e[e[2]] = uint32_t(f);
      ++e[2];
    }
  }
  return edgeFaces;
}

// Refuses a non-manifold mesh, naming the first offending edge.
Status checkManifold(const TriMesh& mesh, const EdgeFaces& edgeFaces) {
  const TopologyStats s = analyzeTopology(mesh);
  if (s.manifold()) return Status::Ok();
  std::string first;
  for (auto& [key, e] : edgeFaces)
    if (e[2] > 2) {
      first = "; e.g. the edge of input-order vertices " + std::to_string(key >> 32) + " and " +
              std::to_string(key & 0xffffffffu) + " has " + std::to_string(e[2]) + " faces";
      break;
    }
  return TopologyError("not a manifold surface: " + plural(s.nonManifoldEdges, "non-manifold edge") +
                       " (more than two faces), " + plural(s.nonManifoldVertices, "non-manifold vertex") +
                       " (faces in more than one fan)" + first +
                       "; the remesher needs a manifold mesh (split or delete the extra sheets first)");
}

// Orientation, spread face to face from one seed per component.
struct Orientation {
  const TriMesh& mesh;
  const EdgeFaces& edgeFaces;
  std::vector<int8_t> flip;  // per face: 1 turned, 0 kept, -1 not reached yet
  std::vector<uint32_t> queue, members;

  // Spreads from `seed` over its component; fails where two faces cannot agree. The
  // component then takes whichever orientation most of its faces had.
  Status spreadFrom(uint32_t seed) {
    flip[seed] = 0;
    queue.assign(1, seed);
    members.clear();
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t f = queue[qi];
      members.push_back(f);
      const Triangle& t = mesh.triangles[f];
      for (int k = 0; k < 3; ++k) PW_RETURN_IF_ERROR(agree(f, t[k], t[(k + 1) % 3]));
    }
    size_t flipped = 0;
    for (uint32_t f : members) flipped += flip[f];
    if (2 * flipped > members.size())
      for (uint32_t f : members) flip[f] ^= 1;
    return Status::Ok();
  }

  // Face f's neighbour across its edge a -> b must run b -> a once both are turned.
  Status agree(uint32_t f, uint32_t a, uint32_t b) {
    const auto& e = edgeFaces.at(edgeKey(a, b));
    if (e[2] != 2) return Status::Ok();
    const uint32_t g = e[0] == f ? e[1] : e[0];
    // Does g run a -> b too (then they disagree as stored)?
    const Triangle& u = mesh.triangles[g];
    bool same = false;
    for (int i = 0; i < 3; ++i) same |= u[i] == a && u[(i + 1) % 3] == b;
    const int8_t want = int8_t(flip[f] ^ (same ? 1 : 0));
    if (flip[g] < 0) {
      flip[g] = want;
      queue.push_back(g);
    } else if (flip[g] != want) {
      return TopologyError("not orientable: faces " + std::to_string(f) + " and " + std::to_string(g) +
                           " cannot agree (a Moebius-like component); the remesher needs an orientable surface");
    }
    return Status::Ok();
  }
};

// Turns faces so that each component agrees with the orientation most of its faces had.
Status orient(TriMesh* mesh, const EdgeFaces& edgeFaces, CleanReport* rep) {
  Orientation o{*mesh, edgeFaces, std::vector<int8_t>(mesh->triangles.size(), -1), {}, {}};
  for (size_t seed = 0; seed < mesh->triangles.size(); ++seed)
    if (o.flip[seed] < 0) PW_RETURN_IF_ERROR(o.spreadFrom(uint32_t(seed)));
  for (size_t f = 0; f < mesh->triangles.size(); ++f)
    if (o.flip[f] == 1) {
      std::swap(mesh->triangles[f][1], mesh->triangles[f][2]);
      ++rep->reorientedFaces;
    }
  return Status::Ok();
}

// One line per repair made, for the user.
void noteRepairs(const CleanOptions& options, CleanReport* rep) {
  if (rep->weldedVertices) rep->notes.push_back("welded " + plural(rep->weldedVertices, "duplicate vertex"));
  if (rep->degenerateFaces)
    rep->notes.push_back("dropped " + plural(rep->degenerateFaces, "degenerate face") + " (a repeated vertex)");
  if (rep->duplicateFaces) rep->notes.push_back("dropped " + plural(rep->duplicateFaces, "duplicate face"));
  if (rep->droppedComponents)
    rep->notes.push_back("dropped " + plural(rep->droppedComponents, "tiny component") + " (" +
                         plural(rep->droppedComponentFaces, "face") + ", at most " +
                         std::to_string(options.tinyComponentFaces) + " each)");
  if (rep->unreferencedVertices)
    rep->notes.push_back("dropped " + plural(rep->unreferencedVertices, "unreferenced vertex"));
  if (rep->reorientedFaces)
    rep->notes.push_back("turned " + plural(rep->reorientedFaces, "face") + " to agree with their neighbours");
}

}  // namespace

StatusOr<TriMesh> cleanMesh(const TriMesh& input, const CleanOptions& options, CleanReport* report) {
  CleanReport local;
  CleanReport& rep = report ? *report : local;
  rep = CleanReport();
  PW_RETURN_IF_ERROR(checkInput(input));
  std::vector<Triangle> faces = distinctFaces(input.triangles, weldVertices(input.positions, &rep), &rep);
  if (faces.empty()) return InvalidArgument("every face is degenerate (a repeated vertex): nothing to remesh");
  dropTinyComponents(input.positions.size(), options, &faces, &rep);
  TriMesh out = compact(input.positions, std::move(faces), &rep);
  const EdgeFaces edgeFaces = edgeFacesOf(out);
  PW_RETURN_IF_ERROR(checkManifold(out, edgeFaces));
  PW_RETURN_IF_ERROR(orient(&out, edgeFaces, &rep));
  noteRepairs(options, &rep);
  return out;
}

}  // namespace patchwave
