// Cleaning before remeshing: repairs that cannot change the surface (welding exact
// duplicates, dropping faces with a repeated vertex, duplicate faces, unreferenced
// vertices, specks of a few faces beside the real surface, inconsistent orientation),
// then the connectivity made manifold (manifold.h: which sheet a non-manifold edge's
// faces belong to is a guess, so each is reported). Only what has no surface is refused.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>
#include <unordered_map>

#include "core/disjoint_sets.h"
#include "core/edge_key.h"
#include "patchwave/remesh.h"
#include "remesh/manifold.h"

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

// Refuses what no repair can mend: no faces (an empty mesh or a point cloud), an index
// out of range, a coordinate that is not finite.
Status checkInput(const TriMesh& input) {
  if (input.triangles.empty() && !input.positions.empty())
    return InvalidArgument("no faces: a point cloud of " + plural(input.positions.size(), "vertex") +
                           ", which Patchwave does not code");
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
TriMesh compact(const std::vector<Vec3>& positions, std::vector<Triangle> faces) {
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
  out.triangles = std::move(faces);
  return out;
}

// Makes `mesh` manifold and consistently oriented (manifold.h); specks the cuts set
// apart go as the input's do.
void makeManifold(const CleanOptions& options, TriMesh* mesh, CleanReport* rep) {
  const remeshing::ManifoldRepair m = remeshing::repairManifold(mesh);
  rep->nonManifoldEdges = m.nonManifoldEdges;
  rep->separatedFaces = m.separatedFaces;
  rep->sheetCuts = m.sheetCuts;
  rep->orientationCuts = m.orientationCuts;
  rep->splitVertices = m.splitVertices;
  rep->addedVertices = m.addedVertices;
  rep->reorientedFaces = m.reorientedFaces;
  if (!m.changedConnectivity()) return;
  const size_t faces = mesh->triangles.size();
  dropTinyComponents(mesh->positions.size(), options, &mesh->triangles, rep);
  if (mesh->triangles.size() != faces) *mesh = compact(mesh->positions, std::move(mesh->triangles));
}

void noteConnectivityRepairs(CleanReport* rep) {
  if (rep->nonManifoldEdges) {
    std::vector<std::string> more;
    if (rep->separatedFaces) more.push_back(plural(rep->separatedFaces, "face") + " left without a partner there");
    if (rep->sheetCuts) more.push_back(plural(rep->sheetCuts, "more edge") + " cut to part the sheets");
    std::string note = "cut " + plural(rep->nonManifoldEdges, "non-manifold edge") + " into manifold sheets";
    for (size_t i = 0; i < more.size(); ++i) note += (i == 0 ? " (" : ", ") + more[i];
    rep->notes.push_back(more.empty() ? note : note + ")");
  } else if (rep->sheetCuts) {  // after orientation cuts alone
    rep->notes.push_back("cut " + plural(rep->sheetCuts, "more edge") + " to part sheets that still met");
  }
  if (rep->orientationCuts)
    rep->notes.push_back("cut " + plural(rep->orientationCuts, "edge") +
                         " where faces could not agree on an orientation (a Moebius-like component)");
  if (rep->splitVertices)
    rep->notes.push_back("split " + plural(rep->splitVertices, "vertex") + " into one copy per fan of faces (" +
                         plural(rep->addedVertices, "vertex") + " added)");
}

// One line per repair made, for the user.
void noteRepairs(const CleanOptions& options, CleanReport* rep) {
  if (rep->weldedVertices) rep->notes.push_back("welded " + plural(rep->weldedVertices, "duplicate vertex"));
  if (rep->degenerateFaces)
    rep->notes.push_back("dropped " + plural(rep->degenerateFaces, "degenerate face") + " (a repeated vertex)");
  if (rep->duplicateFaces) rep->notes.push_back("dropped " + plural(rep->duplicateFaces, "duplicate face"));
  noteConnectivityRepairs(rep);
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
  TriMesh out = compact(input.positions, std::move(faces));
  rep.unreferencedVertices = input.positions.size() - rep.weldedVertices - out.positions.size();
  makeManifold(options, &out, &rep);
  const TopologyStats s = analyzeTopology(out);
  if (!s.manifold() || !s.consistentlyOriented())  // the repairs above guarantee both
    return TopologyError("cleaning left " + plural(s.nonManifoldEdges, "non-manifold edge") + ", " +
                         plural(s.nonManifoldVertices, "non-manifold vertex") + " and " +
                         plural(s.misorientedEdges, "misoriented edge"));
  noteRepairs(options, &rep);
  return out;
}

}  // namespace patchwave
