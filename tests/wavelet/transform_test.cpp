#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "wavelet/transform.h"
#include "wavelet_test_util.h"

using namespace patchwave;
using namespace patchwave::wavelet_test;

namespace {

const WaveletOptions kAllOptions[] = {{WaveletFilter::kButterfly, true},
                                      {WaveletFilter::kButterfly, false},
                                      {WaveletFilter::kLinear, true},
                                      {WaveletFilter::kLinear, false}};

double levelRms(const Hierarchy& h, const std::vector<Vec3>& details, int level) {
  double sum = 0;
  for (uint32_t e = 0; e < h.edgeCount(level); ++e) sum += details[detailOffset(h, level) + e].squaredNorm();
  return std::sqrt(sum / h.edgeCount(level));
}

}  // namespace

TEST_CASE("analysis then synthesis reproduces the input", "[wavelet][transform]") {
  struct Case {
    const char* name;
    TriMesh base;
    int levels;
  };
  const Case cases[] = {
      {"icosahedron", test::icosahedron(), 4},
      {"uv sphere", test::uvSphere(5, 7), 3},
      {"grid", test::grid(3), 4},
      {"cylinder", test::cylinder(7, 2), 3},
      {"torus", test::torus(6, 5), 3},
      {"cube", test::cube(2.0), 4},
      {"tetrahedron", tetrahedron(), 4},
      {"triangle", singleTriangle(), 5},
      {"pillow", pillow(), 4},
      {"fan 9", fan(9, 0.4), 3},
  };
  for (const Case& c : cases) {
    const Hierarchy h = buildOf(c.base, c.levels);
    const std::vector<Vec3> p = perturbed(h, c.base, 0.02, 11);
    const double tolerance = 1e-12 * boundingBox(p).diagonal();
    for (const WaveletOptions& options : kAllOptions) {
      INFO(c.name << ", filter " << int(options.filter) << ", local frame " << options.localFrame);
      const std::vector<Vec3> details = analyze(h, p, options);
      REQUIRE(details.size() == h.vertexCount(c.levels) - h.vertexCount(0));
      // Noise of 2% of the diagonal leaves every level with real details to undo.
      CHECK(levelRms(h, details, c.levels - 1) > 1e-4 * boundingBox(p).diagonal());
      const std::vector<Vec3> base(p.begin(), p.begin() + h.vertexCount(0));
      const std::vector<Vec3> back = synthesize(h, base, details, options);
      CHECK(maxDistance(back, p) <= tolerance);
    }
  }
}

TEST_CASE("Butterfly details vanish on a plane, linear ones on midpoint subdivision", "[wavelet][transform]") {
  const TriMesh base = test::grid(4);
  const Hierarchy h = buildOf(base, 3);
  // The Butterfly reproduces affine functions everywhere but at the square's corners,
  // where the boundary curve bends and the four-point rule rounds it off (no topological
  // corner rule: a boundary vertex of any valence may sit on a smooth curve). There the
  // details stay in the plane.
  auto touchesCorner = [&](int level, uint32_t e) {
    const Edge& edge = h.edge(level, e);
    if (!edge.isBoundary()) return false;
    uint32_t ring[8];
    for (uint32_t v : edge.vertex)
      if (v < h.vertexCount(0) && h.oneRing(level, v, ring, 8) <= 3) return true;
    return false;
  };
  // Lattice coordinates are dyadic, so the rules are exact in floating point.
  const std::vector<Vec3> lattice = midpointPositions(h, base.positions);
  for (bool frame : {true, false}) {
    const std::vector<Vec3> d = analyze(h, lattice, {WaveletFilter::kButterfly, frame});
    REQUIRE(d.size() == h.vertexCount(3) - h.vertexCount(0));
    size_t zero = 0, corner = 0, flat = 0;
    for (int j = 0; j < 3; ++j)
      for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
        const Vec3& x = d[detailOffset(h, j) + e];
        if (touchesCorner(j, e)) {
          ++corner;
          flat += (frame ? x.x() : x.z()) == 0.0;
          CHECK(x.norm() > 1e-3);
        } else {
          zero += x == Vec3::Zero();
        }
      }
    CHECK(corner == 3 * 8);  // each corner's two boundary edges, at every level
    CHECK(flat == corner);
    CHECK(zero == d.size() - corner);
  }
  // Any affine image of the lattice, tilted into 3-D: zero up to rounding, and at the
  // corners no normal component.
  Eigen::Matrix3d m;
  m << 0.8, -0.35, 0.1, 0.3, 0.9, -0.2, 0.45, 0.2, 1.1;
  const Vec3 shift(-0.3, 1.7, 0.25);
  std::vector<Vec3> tilted = lattice;
  for (Vec3& x : tilted) x = m * x + shift;
  const double diag = boundingBox(tilted).diagonal();
  const std::vector<Vec3> d = analyze(h, tilted, {WaveletFilter::kButterfly, true});
  double worst = 0, worstNormal = 0;
  for (int j = 0; j < 3; ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const Vec3& x = d[detailOffset(h, j) + e];
      worstNormal = std::max(worstNormal, std::abs(x.x()));
      if (!touchesCorner(j, e)) worst = std::max(worst, x.norm());
    }
  CHECK(worst <= 1e-14 * diag);
  CHECK(worstNormal <= 1e-14 * diag);
  // Not so a curved surface: the zero above is the rule's, not an accident of analyze.
  std::vector<Vec3> bent = lattice;
  for (Vec3& x : bent) x.z() = x.x() * x.x() * x.y();
  double largest = 0;
  for (const Vec3& x : analyze(h, bent)) largest = std::max(largest, x.norm());
  CHECK(largest > 1e-4);

  // Linear details of a midpoint subdivision are exactly zero on any base.
  for (const TriMesh& b : {test::icosahedron(), test::torus(5, 4), test::cylinder(6, 2)}) {
    const Hierarchy hb = buildOf(b, 3);
    const std::vector<Vec3> mid = midpointPositions(hb, perturbed(hb, b, 0.05, 3));
    size_t zero = 0;
    const std::vector<Vec3> dl = analyze(hb, mid, {WaveletFilter::kLinear, true});
    for (const Vec3& x : dl) zero += x == Vec3::Zero();
    CHECK(zero == dl.size());
    CHECK_FALSE(dl.empty());
  }
}

TEST_CASE("synthesis without details is pure subdivision", "[wavelet][transform]") {
  const TriMesh base = test::torus(5, 4);
  const Hierarchy h = buildOf(base, 3);
  CHECK(synthesize(h, base.positions, {}, {WaveletFilter::kLinear, true}) == midpointPositions(h, base.positions));
  // Butterfly subdivision interpolates: base vertices stay, and a plane stays a plane.
  const TriMesh flat = test::grid(3);
  const Hierarchy hf = buildOf(flat, 3);
  const std::vector<Vec3> s = synthesize(hf, flat.positions, {});
  REQUIRE(s.size() == hf.vertexCount(3));
  size_t planar = 0;
  for (const Vec3& x : s) planar += x.z() == 0.0;
  CHECK(planar == s.size());
  CHECK(std::equal(flat.positions.begin(), flat.positions.end(), s.begin()));
}

TEST_CASE("synthesis level by level equals full synthesis", "[wavelet][transform]") {
  const TriMesh base = test::uvSphere(6, 9);
  const Hierarchy h = buildOf(base, 4);
  const std::vector<Vec3> p = perturbed(h, base, 0.01, 5);
  for (const WaveletOptions& options : kAllOptions) {
    const std::vector<Vec3> details = analyze(h, p, options);
    const std::vector<Vec3> full = synthesize(h, base.positions, details, options);
    // The decoder's way: one level at a time into a buffer it owns, one scratch throughout.
    std::vector<Vec3> stepwise(base.positions);
    PredictionScratch scratch;
    for (int j = 0; j < h.levels(); ++j) {
      synthesizeLevel(h, j, details.data() + detailOffset(h, j), options, &stepwise, &scratch);
      CHECK(stepwise.size() == h.vertexCount(j + 1));
    }
    CHECK(stepwise == full);  // bit for bit
    // A preallocated buffer and no scratch give the same bits.
    std::vector<Vec3> preallocated(h.vertexCount(4), Vec3::Zero());
    std::copy(base.positions.begin(), base.positions.end(), preallocated.begin());
    for (int j = 0; j < h.levels(); ++j)
      synthesizeLevel(h, j, details.data() + detailOffset(h, j), options, &preallocated);
    CHECK(preallocated == full);
  }
}

TEST_CASE("depth-limited synthesis gives the coarser levels", "[wavelet][transform]") {
  const TriMesh base = test::cylinder(6, 2);
  const Hierarchy h = buildOf(base, 4);
  const std::vector<Vec3> p = perturbed(h, base, 0.01, 9);
  const std::vector<Vec3> details = analyze(h, p);
  const std::vector<Vec3> full = synthesize(h, base.positions, details);
  for (int depth = 0; depth <= 4; ++depth) {
    const std::vector<Vec3> partial = synthesize(h, base.positions, details, {}, depth);
    CHECK(partial.size() == h.vertexCount(depth));
    CHECK(std::equal(partial.begin(), partial.end(), full.begin()));  // nested prefix
  }
  CHECK(synthesize(h, base.positions, details, {}, 99).size() == h.vertexCount(4));
  // Details for the first two levels only: the rest is subdivided.
  const std::vector<Vec3> two(details.begin(), details.begin() + detailOffset(h, 2));
  const std::vector<Vec3> coarse = synthesize(h, base.positions, two);
  CHECK(coarse.size() == h.vertexCount(4));
  CHECK(std::equal(coarse.begin(), coarse.begin() + h.vertexCount(2), full.begin()));
  CHECK(maxDistance(coarse, full) > 1e-4);
  // Analysis needs all finest positions.
  CHECK(analyze(h, std::vector<Vec3>(p.begin(), p.end() - 1)).empty());
}

TEST_CASE("Butterfly predicts smooth surfaces far better than the midpoint", "[wavelet][transform]") {
  // A sphere sampled like a normal mesh: each level is the Butterfly subdivision of the
  // previous one, pushed radially onto the sphere. (Midpoint subdivision projected onto
  // the sphere would not do: its parameterisation kinks along the base edges, which
  // costs any wider stencil.)
  const TriMesh ico = test::icosahedron();
  const int levels = 5;
  const Hierarchy h = buildOf(ico, levels);
  std::vector<Vec3> sphere = ico.positions;
  for (int j = 0; j < levels; ++j) {
    synthesizeLevel(h, j, nullptr, {}, &sphere);
    for (size_t v = h.vertexCount(j); v < sphere.size(); ++v) sphere[v].normalize();
  }
  const std::vector<Vec3> b = analyze(h, sphere, {WaveletFilter::kButterfly, true});
  const std::vector<Vec3> l = analyze(h, sphere, {WaveletFilter::kLinear, true});
  for (int j = 0; j < levels; ++j) {
    const double rb = levelRms(h, b, j), rl = levelRms(h, l, j);
    INFO("sphere level " << j << ": Butterfly RMS " << rb << ", linear RMS " << rl << ", ratio " << rb / rl);
    CHECK(rb < 0.3 * rl);
    if (j >= 2) CHECK(rb < 0.1 * rl);
    if (j >= 2) CHECK(rl < 0.3 * levelRms(h, l, j - 1));  // chord error: about 4x a level
    if (j >= 1) CHECK(rb < 0.2 * levelRms(h, b, j - 1));  // Butterfly: faster
  }

  // A torus sampled at its exact parametric positions, every vertex regular: the
  // eight-point rule's cubic precision shows as 16x less error a level.
  const int nu = 8, nv = 6, tl = 4;
  const TriMesh coarse = test::torus(nu, nv);
  const Hierarchy ht = buildOf(coarse, tl);
  const int64_t scale = int64_t(1) << tl, nU = nu * scale, nV = nv * scale;
  std::vector<std::array<int64_t, 2>> uv(ht.vertexCount(tl));
  for (int i = 0; i < nu; ++i)
    for (int k = 0; k < nv; ++k) uv[i * nv + k] = {i * scale, k * scale};
  auto middle = [](int64_t x, int64_t y, int64_t period) {  // on the circle of `period`
    if (y - x > period / 2) y -= period;
    if (x - y > period / 2) x -= period;
    return ((x + y) / 2 + period) % period;
  };
  for (int j = 0; j < tl; ++j)
    for (uint32_t e = 0; e < ht.edgeCount(j); ++e) {
      const auto& x = uv[ht.edge(j, e).vertex[0]];
      const auto& y = uv[ht.edge(j, e).vertex[1]];
      uv[ht.oddVertex(j, e)] = {middle(x[0], y[0], nU), middle(x[1], y[1], nV)};
    }
  std::vector<Vec3> torus(uv.size());
  for (size_t k = 0; k < uv.size(); ++k) {
    const double u = 2 * M_PI * double(uv[k][0]) / double(nU), v = 2 * M_PI * double(uv[k][1]) / double(nV);
    torus[k] = Vec3((1 + 0.35 * std::cos(v)) * std::cos(u), (1 + 0.35 * std::cos(v)) * std::sin(u), 0.35 * std::sin(v));
  }
  const std::vector<Vec3> tb = analyze(ht, torus, {WaveletFilter::kButterfly, true});
  const std::vector<Vec3> tlin = analyze(ht, torus, {WaveletFilter::kLinear, true});
  for (int j = 1; j < tl; ++j) {
    INFO("torus level " << j << ": Butterfly RMS " << levelRms(ht, tb, j) << ", linear RMS " << levelRms(ht, tlin, j));
    CHECK(levelRms(ht, tb, j) < 0.1 * levelRms(ht, tlin, j));
    CHECK(levelRms(ht, tb, j) < 0.1 * levelRms(ht, tb, j - 1));
  }
}

TEST_CASE("a cube with its edges as creases stays a cube at every level, whatever its vertex order",
          "[wavelet][transform][creases]") {
  const TriMesh cube = test::shuffled(test::cube(2.0), 3);
  Hierarchy h = buildOf(cube, 4);
  // The cube's edges part faces at 90 degrees; the face diagonals are flat.
  std::vector<uint8_t> crease(h.edgeCount(0), 0);
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    const Edge& edge = h.edge(0, e);
    const Vec3 d = cube.positions[edge.vertex[1]] - cube.positions[edge.vertex[0]];
    crease[e] = (d.array().abs() > 0).count() == 1;  // along one axis
  }
  REQUIRE(std::count(crease.begin(), crease.end(), 1) == 12);
  REQUIRE(h.markCreases(crease).ok());
  const std::vector<Vec3> s = synthesize(h, cube.positions, {});
  // Every vertex on the cube's surface, every crease vertex on a cube edge.
  for (int level = 1; level <= 4; ++level) {
    size_t onSurface = 0, onEdges = 0, creaseVertices = 0;
    for (uint32_t v = 0; v < h.vertexCount(level); ++v) {
      const Vec3& x = s[v];
      int atFace = 0;
      for (int a = 0; a < 3; ++a) atFace += std::abs(x[a]) < 1e-12 || std::abs(x[a] - 2.0) < 1e-12;
      onSurface += atFace >= 1 && (x.array() >= -1e-12).all() && (x.array() <= 2.0 + 1e-12).all();
      if (h.creaseDegree(level, v) == 0) continue;
      ++creaseVertices;
      onEdges += atFace >= 2;
    }
    CAPTURE(level);
    CHECK(onSurface == h.vertexCount(level));
    CHECK(creaseVertices == 8 + 12 * ((size_t(1) << level) - 1));
    CHECK(onEdges == creaseVertices);
  }
  // Without the creases the Butterfly rounds the cube off.
  Hierarchy smooth = buildOf(cube, 2);
  const std::vector<Vec3> rounded = synthesize(smooth, cube.positions, {});
  size_t off = 0;
  for (const Vec3& x : rounded) off += (x.array() < -1e-9).any() || (x.array() > 2.0 + 1e-9).any();
  CHECK(off > 0);
}
