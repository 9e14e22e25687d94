#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "hierarchy/hierarchy.h"
#include "patchwave/topology.h"
#include "support/hierarchy_helpers.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

using test::buildOf;

TriMesh levelMesh(const Hierarchy& h, int level, const std::vector<Vec3>& finest) {
  TriMesh m;
  m.positions.assign(finest.begin(), finest.begin() + h.vertexCount(level));
  m.triangles = h.faces(level);
  return m;
}

Triangle rotatedToMin(Triangle t) {
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

}  // namespace

TEST_CASE("level counts follow V+E, 4^j F, and keep topology", "[hierarchy]") {
  const std::vector<TriMesh> bases = {test::icosahedron(), test::torus(6, 5), test::cylinder(7, 2), test::grid(3)};
  for (const TriMesh& base : bases) {
    const Hierarchy h = buildOf(base, 4);
    const TopologyStats ref = analyzeTopology(base);
    const std::vector<Vec3> p = midpointPositions(h, base.positions);
    for (int j = 0; j <= 4; ++j) {
      CHECK(h.faceCount(j) == base.triangles.size() << (2 * j));
      const TopologyStats s = analyzeTopology(levelMesh(h, j, p));
      CHECK(s.edges == h.edgeCount(j));
      CHECK(s.eulerCharacteristic == ref.eulerCharacteristic);
      CHECK(s.boundaryLoops == ref.boundaryLoops);
      CHECK(s.unreferencedVertices == 0);
      CHECK(s.manifold());
      CHECK(s.consistentlyOriented());
      if (j < 4) {
        CHECK(h.vertexCount(j + 1) == h.vertexCount(j) + h.edgeCount(j));
        CHECK(h.edgeCount(j + 1) == 2 * h.edgeCount(j) + 3 * h.faceCount(j));
      }
    }
  }
}

TEST_CASE("a faces-only finest level has the complete one's faces and counts, and no edges", "[hierarchy]") {
  for (const TriMesh& base : {test::icosahedron(), test::cylinder(7, 2), test::grid(3)}) {
    const Hierarchy complete = buildOf(base, 3);
    auto built = Hierarchy::build(uint32_t(base.positions.size()), base.triangles, 3, FinestLevel::kFacesOnly);
    REQUIRE(built.ok());
    const Hierarchy& h = *built;
    REQUIRE(h.levels() == 3);
    for (int j = 0; j <= 3; ++j) {
      CHECK(h.vertexCount(j) == complete.vertexCount(j));
      CHECK(h.faces(j) == complete.faces(j));
      if (j < 3) CHECK(h.edgeCount(j) == complete.edgeCount(j));
    }
    CHECK(h.edgeCount(3) == 0);
    // The level above it has edges and stencils, but no children.
    uint32_t child[4];
    CHECK(h.edgeChildren(2, 0, child) == 0);
    CHECK(complete.edgeChildren(2, 0, child) >= 3);
    for (uint32_t e = 0; e < h.edgeCount(2); ++e) {
      const OddStencil a = h.stencil(2, e), b = complete.stencil(2, e);
      CHECK((a.a == b.a && a.b == b.b && a.c == b.c && a.d == b.d && a.wing == b.wing));
    }
    CHECK(h.memoryBytes() < complete.memoryBytes());
  }
}

TEST_CASE("children 4f+k, odd vertices, base ancestors", "[hierarchy]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = buildOf(base, 3);
  for (int j = 0; j < 3; ++j) {
    for (uint32_t f = 0; f < h.faceCount(j); ++f) {
      const Triangle& t = h.faces(j)[f];
      const auto& fe = h.faceEdges(j, f);
      const uint32_t m0 = h.oddVertex(j, fe[0]), m1 = h.oddVertex(j, fe[1]), m2 = h.oddVertex(j, fe[2]);
      CHECK(h.faces(j + 1)[4 * f + 0] == Triangle{t[0], m0, m2});
      CHECK(h.faces(j + 1)[4 * f + 1] == Triangle{m0, t[1], m1});
      CHECK(h.faces(j + 1)[4 * f + 2] == Triangle{m2, m1, t[2]});
      CHECK(h.faces(j + 1)[4 * f + 3] == Triangle{m0, m1, m2});
    }
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const uint32_t v = h.oddVertex(j, e);
      CHECK(h.vertexLevel(v) == j + 1);
      CHECK(h.edgeOfOddVertex(v) == e);
    }
  }
  CHECK(Hierarchy::baseAncestor(3, 4 * (4 * (4 * 7 + 1) + 2) + 3) == 7);
  CHECK(h.vertexLevel(11) == 0);
}

TEST_CASE("edges are numbered in face-scan order", "[hierarchy]") {
  const Hierarchy h = buildOf(test::icosahedron(), 2);
  for (int j = 0; j <= 2; ++j) {
    uint32_t nextNew = 0;
    for (uint32_t f = 0; f < h.faceCount(j); ++f)
      for (int k = 0; k < 3; ++k) {
        const uint32_t e = h.faceEdges(j, f)[k];
        if (e == nextNew) {
          const Triangle& t = h.faces(j)[f];
          CHECK(h.edge(j, e).vertex[0] == t[k]);
          CHECK(h.edge(j, e).vertex[1] == t[(k + 1) % 3]);
          CHECK(h.edge(j, e).face[0] == f);
          ++nextNew;
        } else {
          CHECK(e < nextNew);  // seen before, never skipped ahead
        }
      }
    CHECK(nextNew == h.edgeCount(j));
  }
}

TEST_CASE("one-ring: valence, counter-clockwise order, boundary ends", "[hierarchy]") {
  const Hierarchy h = buildOf(test::icosahedron(), 2);
  uint32_t ring[32];
  for (int j = 0; j <= 2; ++j) {
    std::set<Triangle> faces;
    for (const Triangle& t : h.faces(j)) faces.insert(rotatedToMin(t));
    for (uint32_t v = 0; v < h.vertexCount(j); ++v) {
      bool boundary = true;
      const size_t n = h.oneRing(j, v, ring, 32, &boundary);
      CHECK_FALSE(boundary);
      CHECK(n == (v < 12 ? 5u : 6u));
      for (size_t i = 0; i < n; ++i) CHECK(faces.count(rotatedToMin({v, ring[i], ring[(i + 1) % n]})) == 1);
    }
  }

  const TriMesh grid = test::grid(2);
  const Hierarchy g = buildOf(grid, 1);
  const TopologyStats s = analyzeTopology(grid);
  REQUIRE(s.boundaryLoops == 1);
  size_t boundaryVertices = 0;
  for (uint32_t v = 0; v < g.vertexCount(1); ++v) {
    bool boundary = false;
    const size_t n = g.oneRing(1, v, ring, 32, &boundary);
    if (!boundary) continue;
    ++boundaryVertices;
    // The first and last neighbours are joined to v by boundary edges.
    for (uint32_t end : {ring[0], ring[n - 1]}) {
      bool found = false;
      for (uint32_t e = 0; e < g.edgeCount(1); ++e) {
        const Edge& edge = g.edge(1, e);
        if (std::minmax(edge.vertex[0], edge.vertex[1]) == std::minmax(v, end)) found = edge.isBoundary();
      }
      CHECK(found);
    }
  }
  CHECK(boundaryVertices == 16);  // the 5x5 lattice's rim
  // A small capacity still reports the full valence.
  CHECK(h.oneRing(0, 0, ring, 2) == 5);
}

TEST_CASE("Butterfly stencil reproduces a plane exactly", "[hierarchy]") {
  // On a planar lattice every position is an affine function of the lattice coordinates,
  // which the eight-point rule reproduces: so a wrong a/b/c/d/wing breaks exactness.
  const TriMesh grid = test::grid(4);
  const Hierarchy h = buildOf(grid, 2);
  const std::vector<Vec3> p = midpointPositions(h, grid.positions);
  size_t complete = 0, boundary = 0;
  for (int j = 0; j < 2; ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const OddStencil s = h.stencil(j, e);
      const Vec3 actual = p[h.oddVertex(j, e)];
      if (s.boundary) {
        REQUIRE(s.before != kNone);
        REQUIRE(s.after != kNone);
        const Vec3 fourPoint = (-p[s.before] + 9 * p[s.a] + 9 * p[s.b] - p[s.after]) / 16;
        // Straight runs of the square's rim are reproduced; corners bend the curve.
        const bool straight = ((p[s.before] - p[s.a]) - (p[s.a] - p[s.b])).norm() < 1e-12 &&
                              ((p[s.b] - p[s.after]) - (p[s.a] - p[s.b])).norm() < 1e-12;
        if (straight) {
          CHECK((fourPoint - actual).norm() < 1e-12);
          ++boundary;
        }
        continue;
      }
      if (std::count(s.wing.begin(), s.wing.end(), kNone) > 0) continue;
      const Vec3 butterfly = 0.5 * (p[s.a] + p[s.b]) + 0.125 * (p[s.c] + p[s.d]) -
                             0.0625 * (p[s.wing[0]] + p[s.wing[1]] + p[s.wing[2]] + p[s.wing[3]]);
      CHECK((butterfly - actual).norm() < 1e-12);
      // c and d are on opposite sides of the edge.
      const Vec3 n = (p[s.b] - p[s.a]).cross(p[s.c] - p[s.a]);
      CHECK(n.dot((p[s.b] - p[s.a]).cross(p[s.d] - p[s.a])) < 0);
      ++complete;
    }
  CHECK(complete > 100);
  CHECK(boundary > 20);
}

TEST_CASE("levelStencils gives every edge's stencil, with boundaries and creases", "[hierarchy]") {
  auto same = [](const OddStencil& x, const OddStencil& y) {
    return x.a == y.a && x.b == y.b && x.c == y.c && x.d == y.d && x.wing == y.wing && x.before == y.before &&
           x.after == y.after && x.boundary == y.boundary && x.crease == y.crease && x.creaseA == y.creaseA &&
           x.creaseB == y.creaseB;
  };
  // A cylinder has two boundary loops; the cube's edges are creases (every wing across
  // one is kNone, every endpoint on one flagged).
  Hierarchy open = buildOf(test::shuffled(test::cylinder(7, 4), 5), 3);
  const TriMesh cube = test::shuffled(test::cube(), 2);
  Hierarchy creased = buildOf(cube, 3);
  std::vector<uint8_t> crease(creased.edgeCount(0), 0);
  for (uint32_t e = 0; e < creased.edgeCount(0); ++e) {
    const Edge& edge = creased.edge(0, e);
    const Vec3 d = cube.positions[edge.vertex[1]] - cube.positions[edge.vertex[0]];
    crease[e] = (d.array().abs() > 0).count() == 1;
  }
  REQUIRE(creased.markCreases(crease).ok());
  for (const Hierarchy* h : {&open, &creased}) {
    size_t boundary = 0, creaseEdges = 0;
    UninitializedVector<OddStencil> all;
    for (int j = 0; j < h->levels(); ++j) {
      h->levelStencils(j, &all);
      REQUIRE(all.size() == h->edgeCount(j));
      for (uint32_t e = 0; e < h->edgeCount(j); ++e) {
        INFO("level " << j << " edge " << e);
        CHECK(same(all[e], h->stencil(j, e)));
        boundary += all[e].boundary;
        creaseEdges += all[e].crease;
      }
    }
    CHECK(boundary + creaseEdges > 50);
  }
}

TEST_CASE("PGC edge tree: 4 children inside, 3 on a boundary, one parent each", "[hierarchy]") {
  for (const TriMesh& base : {test::icosahedron(), test::grid(3)}) {
    const Hierarchy h = buildOf(base, 3);
    for (int j = 0; j < 3; ++j) {
      std::vector<int> parents(h.edgeCount(j + 1), 0);
      for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
        uint32_t c[4];
        const int n = h.edgeChildren(j, e, c);
        CHECK(n == (h.edge(j, e).isBoundary() ? 3 : 4));
        const uint32_t m = h.oddVertex(j, e);
        // The halves run from each endpoint to the odd vertex.
        for (int k = 0; k < 2; ++k) {
          const Edge& half = h.edge(j + 1, c[k]);
          CHECK(std::minmax(half.vertex[0], half.vertex[1]) == std::minmax(h.edge(j, e).vertex[k], m));
        }
        // An interior child joins two odd vertices and does not touch e's odd vertex.
        for (int k = 2; k < n; ++k) {
          const Edge& inner = h.edge(j + 1, c[k]);
          CHECK(h.vertexLevel(inner.vertex[0]) == j + 1);
          CHECK(h.vertexLevel(inner.vertex[1]) == j + 1);
          CHECK(inner.vertex[0] != m);
          CHECK(inner.vertex[1] != m);
        }
        for (int k = 0; k < n; ++k) {
          ++parents[c[k]];
          CHECK(h.edgeParent(j + 1, c[k]) == e);
        }
      }
      CHECK(std::all_of(parents.begin(), parents.end(), [](int x) { return x == 1; }));
    }
  }
}

TEST_CASE("invalid bases are refused with a reason", "[hierarchy]") {
  TriMesh m = test::icosahedron();
  m.triangles.push_back({0, 1, 40});
  auto outOfRange = Hierarchy::build(12, m.triangles, 1);
  REQUIRE_FALSE(outOfRange.ok());
  CHECK(outOfRange.status().message().find("vertex 40") != std::string::npos);

  TriMesh flipped = test::icosahedron();
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  auto misoriented = Hierarchy::build(12, flipped.triangles, 1);
  REQUIRE_FALSE(misoriented.ok());
  CHECK(misoriented.status().message().find("orientation") != std::string::npos);

  std::vector<Triangle> fin = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  auto nonManifold = Hierarchy::build(5, fin, 1);
  REQUIRE_FALSE(nonManifold.ok());
  CHECK(nonManifold.status().message().find("non-manifold") != std::string::npos);

  std::vector<Triangle> bowtie = {{0, 1, 2}, {0, 3, 4}};
  auto pinched = Hierarchy::build(5, bowtie, 1);
  REQUIRE_FALSE(pinched.ok());
  CHECK(pinched.status().message().find("non-manifold vertex") != std::string::npos);

  CHECK_FALSE(Hierarchy::build(12, test::icosahedron().triangles, 15).ok());
  CHECK_FALSE(Hierarchy::build(0, {}, 1).ok());
}
