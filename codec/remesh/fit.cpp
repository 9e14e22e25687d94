// Least-squares fit of the finest level to the input (remesh_internal.h, fitToInput).
//
// Why: resampling puts every vertex on the input, so between vertices the flat faces
// cut chords under every curved or rough stretch and the remesh's error is one-sided.
// Moving the vertices a little along their normals, so that the faces pass through the
// input in the mean, halves such an error where it is curvature and averages out scan
// noise the vertices would otherwise sample. Measured at the default sizes: bunny 82.83
// -> 84.98 dB, horse 88.20 -> 90.02, venus 85.23 -> 88.01.
//
// How: three samples a face of the input, at barycentric (2/3, 1/6, 1/6) and its
// rotations, each weighing a third of the face's area. Each is matched to its nearest
// point on the remesh, kept only on a face facing its way (within 60 degrees) and
// within half the local shortest edge: a thin part's other side is no match. A match at
// barycentric b on a remesh face of unit normal n, at signed distance r along n, asks
// for offsets t_k along the corners' vertex normals N_k with sum_k a_k t_k = r, a_k =
// b_k (N_k . n). The offsets minimise sum_s w_s (sum_k a_sk t_k - r_s)^2 + lambda sum_k
// d_k t_k^2 (d_k = sum_s w_s a_sk^2, so the ridge is scale-free) by damped Jacobi
// sweeps, each move capped at a share of the vertex's shortest edge. A face the moves
// would turn by more than kMaxTurn gets its corners back (so fits never fold). Boundary
// and crease vertices stay: they lie on curves of the input, which a normal move would
// leave. So do the corners of remesh faces that face against the input close by (folds,
// thin parts), and (fitLevels) the corners of edges whose two faces turn by more than
// 120 degrees: an odd vertex's frame follows those faces' normals, unstably there, and
// a small move could turn its detail from the normal, coded first, to the tangents,
// coded last (venus: one such vertex kept the viewer fetching 74 % of the bundle at
// its default view instead of 31 %).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <system_error>
#include <thread>

#include "core/parallel.h"
#include "hierarchy/hierarchy.h"
#include "metric/bvh.h"
#include "remesh/remesh_internal.h"

namespace patchwave::remeshing {

namespace {

// Measured on bunny, horse and venus (remesh PSNR): ridge 0.05 / 0.2 / 0.5 / 1 gave
// 84.74 / 84.88 / 84.87 / 84.68 dB on the bunny (the others alike); a cap of 0.2 / 0.1 /
// 0.07 / 0.05 of the shortest edge 84.88 / 84.97 / 84.99 / 84.97 (larger moves are
// mostly mismatches); a second fit after re-matching lost 0.4-1.2 dB.
constexpr double kRidge = 0.2;
constexpr double kDamping = 0.6;  // Jacobi step: sweeps converge without oscillating
constexpr int kSweeps = 12;
constexpr double kMaxMove = 0.08;     // of the vertex's shortest edge
constexpr double kMinFacing = 0.5;    // cosine between a sample's face and its match's
constexpr double kMaxTurn = 0.9;      // cosine: a face turned more gets its corners back
constexpr size_t kChunkFaces = 4096;  // input faces a chunk (fixed: results do not depend on threads)
// |n0 + n1|^2 of an edge's two unit face normals below which its odd vertex's frame is
// unstable (1: the faces meet at more than 120 degrees of turn).
constexpr double kUnstableFrame = 1.0;

struct Sample {
  uint32_t face;
  double weight, residual;
  std::array<double, 3> a;  // b_k (N_k . n) of the face's corners, 0 for fixed ones
};

struct Shape {
  std::vector<Vec3> faceNormal, vertexNormal;  // unit (0 where degenerate)
  std::vector<double> shortest;                // shortest edge at each vertex
};

Shape shapeOf(const TriMesh& m) {
  Shape s{unitFaceNormals(m), vertexNormals(m.positions, m.triangles), {}};
  s.shortest.assign(m.positions.size(), std::numeric_limits<double>::infinity());
  for (const Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = t[k], w = t[(k + 1) % 3];
      const double e = (m.positions[w] - m.positions[v]).norm();
      s.shortest[v] = std::min(s.shortest[v], e);
      s.shortest[w] = std::min(s.shortest[w], e);
    }
  return s;
}

// The samples of input faces [begin, end) that match the remesh (Sample::a over every
// corner; the caller zeroes those of vertices that stay), and in `against` the remesh
// faces that samples near them face against.
void matchSamples(const TriMesh& input, const TriMesh& remesh, const Shape& shape, const metric::TriangleBvh& bvh,
                  size_t begin, size_t end, std::vector<Sample>* out, std::vector<uint32_t>* against) {
  uint32_t hint = kNone;
  for (size_t f = begin; f < end; ++f) {
    const Triangle& t = input.triangles[f];
    const Vec3& a = input.positions[t[0]];
    const Vec3& b = input.positions[t[1]];
    const Vec3& c = input.positions[t[2]];
    const Vec3 cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    if (!(area > 0)) continue;
    const Vec3 inputNormal = cross / (2 * area);
    for (int k = 0; k < 3; ++k) {
      const Vec3 x = k == 0   ? Vec3((4 * a + b + c) / 6)
                     : k == 1 ? Vec3((a + 4 * b + c) / 6)
                              : Vec3((a + b + 4 * c) / 6);
      const metric::NearestHit hit = bvh.nearest(x, hint);
      if (hit.face == ~0u) continue;
      hint = hit.face;
      const Triangle& r = remesh.triangles[hit.face];
      const double local = std::min({shape.shortest[r[0]], shape.shortest[r[1]], shape.shortest[r[2]]});
      if (!(hit.squaredDistance < 0.25 * local * local)) continue;
      const Vec3& n = shape.faceNormal[hit.face];
      if (n.dot(inputNormal) < kMinFacing) {
        // Against the input nearby: a fold, or a thin part's other side, where moves
        // along the normals make things worse.
        against->push_back(hit.face);
        continue;
      }
      const std::array<double, 3> bary =
          barycentric3(hit.point, remesh.positions[r[0]], remesh.positions[r[1]], remesh.positions[r[2]]);
      Sample s{hit.face, area / 3, (x - hit.point).dot(n), {}};
      for (int m = 0; m < 3; ++m) s.a[m] = bary[m] * shape.vertexNormal[r[m]].dot(n);
      out->push_back(s);
    }
  }
}

// Damped Jacobi sweeps for the offsets along the vertex normals.
std::vector<double> solveOffsets(const TriMesh& remesh, const Shape& shape, const std::vector<uint8_t>& fixed,
                                 const std::vector<Sample>& samples) {
  const size_t n = remesh.positions.size();
  std::vector<double> diagonal(n, 0.0), offset(n, 0.0), gradient(n);
  for (const Sample& s : samples)
    for (int m = 0; m < 3; ++m) diagonal[remesh.triangles[s.face][m]] += s.weight * s.a[m] * s.a[m];
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    std::fill(gradient.begin(), gradient.end(), 0.0);
    for (const Sample& s : samples) {
      const Triangle& r = remesh.triangles[s.face];
      const double left = s.residual - (s.a[0] * offset[r[0]] + s.a[1] * offset[r[1]] + s.a[2] * offset[r[2]]);
      for (int m = 0; m < 3; ++m) gradient[r[m]] += s.weight * s.a[m] * left;
    }
    for (size_t v = 0; v < n; ++v) {
      if (fixed[v] || !(diagonal[v] > 0)) continue;
      const double g = gradient[v] - kRidge * diagonal[v] * offset[v];
      const double cap = kMaxMove * shape.shortest[v];
      offset[v] = std::clamp(offset[v] + kDamping * g / ((1 + kRidge) * diagonal[v]), -cap, cap);
    }
  }
  return offset;
}

}  // namespace

FitReport fitToInput(const TriMesh& input, const std::vector<uint8_t>& fixed, unsigned threads, TriMesh* remesh,
                     const metric::TriangleBvh* remeshBvh) {
  FitReport report;
  const Shape shape = shapeOf(*remesh);
  std::optional<metric::TriangleBvh> own;
  if (!remeshBvh) own.emplace(*remesh);
  const metric::TriangleBvh& bvh = remeshBvh ? *remeshBvh : *own;
  const size_t chunks = (input.triangles.size() + kChunkFaces - 1) / kChunkFaces;
  std::vector<std::vector<Sample>> matched(chunks);
  std::vector<std::vector<uint32_t>> against(chunks);
  forEachChunk(chunks, resolveThreads(threads), [&](size_t c) {
    matchSamples(input, *remesh, shape, bvh, c * kChunkFaces, std::min(input.triangles.size(), (c + 1) * kChunkFaces),
                 &matched[c], &against[c]);
  });
  // The corners of faces that face against input close to them stay too.
  std::vector<uint8_t> hold = fixed;
  for (const auto& faces : against)
    for (const uint32_t f : faces)
      for (const uint32_t v : remesh->triangles[f]) hold[v] = 1;
  std::vector<Sample> samples;
  for (const auto& m : matched) samples.insert(samples.end(), m.begin(), m.end());
  for (Sample& s : samples)
    for (int k = 0; k < 3; ++k)
      if (hold[remesh->triangles[s.face][k]]) s.a[k] = 0;
  report.samples = samples.size();
  std::vector<double> offset = solveOffsets(*remesh, shape, hold, samples);

  // Faces the moves would turn too far get their corners back, until none does.
  std::vector<Vec3>& p = remesh->positions;
  auto moved = [&](uint32_t v) { return Vec3(p[v] + offset[v] * shape.vertexNormal[v]); };
  for (bool again = true; again;) {
    again = false;
    for (size_t f = 0; f < remesh->triangles.size(); ++f) {
      const Triangle& t = remesh->triangles[f];
      if ((offset[t[0]] == 0 && offset[t[1]] == 0 && offset[t[2]] == 0) || shape.faceNormal[f].squaredNorm() == 0)
        continue;
      const Vec3 a = moved(t[0]);
      const Vec3 n = (moved(t[1]) - a).cross(moved(t[2]) - a).normalized();
      if (n.dot(shape.faceNormal[f]) >= kMaxTurn) continue;
      for (const uint32_t v : t) {
        if (offset[v] != 0) ++report.reverted;
        offset[v] = 0;
      }
      again = true;
    }
  }
  for (size_t v = 0; v < p.size(); ++v) {
    if (offset[v] == 0) continue;
    p[v] += offset[v] * shape.vertexNormal[v];
    ++report.moved;
  }
  return report;
}

namespace {

// The vertices that stay: 1 on boundaries and creases, 2 at the corners of edges whose
// frames are unstable (see the top); returns how many are 2.
size_t fixedVertices(const Hierarchy& h, const std::vector<Vec3>& p, std::vector<uint8_t>* fixed) {
  const int L = h.levels();
  fixed->assign(h.vertexCount(L), 0);
  for (uint32_t e = 0; e < h.edgeCount(L); ++e) {
    const Edge& edge = h.edge(L, e);
    if (edge.isBoundary() || h.isCrease(L, e)) (*fixed)[edge.vertex[0]] = (*fixed)[edge.vertex[1]] = 1;
  }
  UninitializedVector<OddStencil> stencils;
  size_t unstable = 0;
  for (int j = 0; j < L; ++j) {
    h.levelStencils(j, &stencils);
    for (const OddStencil& s : stencils) {
      if (s.d == kNone) continue;
      const Vec3 n0 = (p[s.b] - p[s.a]).cross(p[s.c] - p[s.a]).normalized();
      const Vec3 n1 = (p[s.a] - p[s.b]).cross(p[s.d] - p[s.b]).normalized();
      if (!((n0 + n1).squaredNorm() < kUnstableFrame)) continue;
      for (const uint32_t v : {s.a, s.b, s.c, s.d}) {
        unstable += (*fixed)[v] != 2;
        (*fixed)[v] = 2;
      }
    }
  }
  return unstable;
}

}  // namespace

FitReport fitLevels(const TriMesh& input, const Hierarchy& h, unsigned threads, std::vector<Vec3>* positions) {
  const int L = h.levels();
  TriMesh fine;
  fine.positions = std::move(*positions);
  fine.triangles = h.faces(L);
  // The remesh's BVH builds on a helper while the vertices that stay are found (the
  // fit's longest serial step: 1.8 s of a million-face sphere's 4.7).
  std::optional<metric::TriangleBvh> bvh;
  std::thread helper;
  if (resolveThreads(threads) > 1) {
    try {
      helper = std::thread([&] { bvh.emplace(fine); });
    } catch (const std::system_error&) {}
  }
  std::vector<uint8_t> fixed;
  const size_t unstable = fixedVertices(h, fine.positions, &fixed);
  if (helper.joinable()) helper.join();
  if (!bvh) bvh.emplace(fine);
  FitReport report = fitToInput(input, fixed, threads, &fine, &*bvh);
  report.unstable = unstable;
  *positions = std::move(fine.positions);
  return report;
}

}  // namespace patchwave::remeshing
