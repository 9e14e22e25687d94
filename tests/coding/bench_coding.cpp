// Speed and compression figures of the entropy coder. To reproduce:
//
//   cmake -S . -B build && cmake --build build --target bench_coding -j2
//   ./build/tests/coding/bench_coding            # speed + stream sizes (~5 s)
//   ./build/tests/coding/bench_coding --speed    # speed only
//   ./build/tests/coding/bench_coding --sizes    # stream sizes only
//   ./build/tests/coding/bench_coding --rd       # all, plus PSNR of prefixes (~1 min)
//
// 1. Speed on the level-7 octahedron hierarchy (131072 faces) with synthetic details.
//    Times are the best of 7 runs. glibc returns freed lists to the system, so each
//    encoder and decoder creation page-faults its memory again; with
//    MALLOC_MMAP_THRESHOLD_=1000000000 MALLOC_TRIM_THRESHOLD_=1000000000 it does not.
// 2. Stream sizes of the context modes and pass orders, on synthetic and (when
//    ../shared/data is there) real details: bunny_sgim_sr7.ply against midpoint prediction.
// 3. With --rd: PSNR of decoded prefixes of the bunny for each normal shift and pass order.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "coding/coding.h"
#include "coding/coding_test_data.h"
#include "patchwave/metric.h"
#include "patchwave/semi_regular.h"

using namespace patchwave;

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Binary little-endian PLY with float x, y, z and uchar-int faces (the shared meshes).
bool readPly(const std::string& path, TriMesh* mesh) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string line;
  size_t vertices = 0, faces = 0;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream words(line);
    std::string a, b;
    size_t n = 0;
    words >> a >> b >> n;
    if (a == "element" && b == "vertex") vertices = n;
    if (a == "element" && b == "face") faces = n;
  }
  mesh->positions.resize(vertices);
  for (auto& p : mesh->positions) {
    float xyz[3];
    in.read(reinterpret_cast<char*>(xyz), 12);
    p = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  mesh->triangles.resize(faces);
  for (auto& t : mesh->triangles) {
    unsigned char count = 0;
    int32_t v[3];
    in.read(reinterpret_cast<char*>(&count), 1);
    in.read(reinterpret_cast<char*>(v), 12);
    if (count != 3) return false;
    t = {uint32_t(v[0]), uint32_t(v[1]), uint32_t(v[2])};
  }
  return bool(in);
}

// A frame a decoder computes from level j: the normal of the edge's faces, the edge
// direction made orthogonal to it, and their cross product.
void edgeFrame(const Hierarchy& h, int j, uint32_t e, const std::vector<Vec3>& p, Vec3 axes[3]) {
  const Edge& edge = h.edge(j, e);
  Vec3 n = Vec3::Zero();
  for (uint32_t f : edge.face) {
    if (f == kNone) continue;
    const Triangle& t = h.faces(j)[f];
    n += (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
  }
  n = n.norm() > 0 ? n.normalized() : Vec3(0, 0, 1);
  Vec3 t1 = p[edge.vertex[1]] - p[edge.vertex[0]];
  t1 -= t1.dot(n) * n;
  t1 = t1.norm() > 0 ? t1.normalized() : n.unitOrthogonal();
  axes[0] = n;
  axes[1] = t1;
  axes[2] = n.cross(t1);
}

// Midpoint-prediction details of a semi-regular mesh, in edge frames.
std::vector<Vec3> midpointAnalysis(const Hierarchy& h, const std::vector<Vec3>& p) {
  std::vector<Vec3> d(coefficientCount(h));
  const uint32_t v0 = h.vertexCount(0);
  for (int j = 0; j < h.levels(); ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      Vec3 axes[3];
      edgeFrame(h, j, e, p, axes);
      const Edge& edge = h.edge(j, e);
      const Vec3 delta = p[h.oddVertex(j, e)] - 0.5 * (p[edge.vertex[0]] + p[edge.vertex[1]]);
      d[h.oddVertex(j, e) - v0] = Vec3(delta.dot(axes[0]), delta.dot(axes[1]), delta.dot(axes[2]));
    }
  return d;
}

TriMesh midpointSynthesis(const Hierarchy& h, const std::vector<Vec3>& base, const std::vector<Vec3>& d) {
  TriMesh m;
  m.positions.resize(h.vertexCount(h.levels()));
  std::copy(base.begin(), base.end(), m.positions.begin());
  const uint32_t v0 = h.vertexCount(0);
  for (int j = 0; j < h.levels(); ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      Vec3 axes[3];
      edgeFrame(h, j, e, m.positions, axes);
      const Edge& edge = h.edge(j, e);
      const Vec3& c = d[h.oddVertex(j, e) - v0];
      m.positions[h.oddVertex(j, e)] = 0.5 * (m.positions[edge.vertex[0]] + m.positions[edge.vertex[1]]) +
                                       c[0] * axes[0] + c[1] * axes[1] + c[2] * axes[2];
    }
  m.triangles = h.faces(h.levels());
  return m;
}

ZerotreeStream encodeOrDie(const Hierarchy& h, const QuantizedDetails& q, const ZerotreeOptions& o = {}) {
  auto s = encodeZerotree(h, baseRoots(h), q, o);
  if (!s.ok()) {
    std::fprintf(stderr, "encode failed: %s\n", s.status().message().c_str());
    std::exit(1);
  }
  return std::move(s).value();
}

QuantizedDetails quantizeOrDie(const Hierarchy& h, const std::vector<Vec3>& d, const QuantizerParams& p) {
  auto q = quantize(h, d, p);
  if (!q.ok()) {
    std::fprintf(stderr, "quantize failed: %s\n", q.status().message().c_str());
    std::exit(1);
  }
  return std::move(q).value();
}

void speed(const Hierarchy& h, const std::vector<Vec3>& details, const QuantizerParams& params) {
  const QuantizedDetails q = quantizeOrDie(h, details, params);
  // Best of several runs: the machine is shared, and the minimum is the repeatable figure.
  const int repeats = 7;
  ZerotreeStream s;
  double enc = 1e9;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    s = encodeOrDie(h, q);
    enc = std::min(enc, seconds(t0));
  }
  const double mb = s.bytes.size() / 1e6;
  const double decisions = double(s.points.back().decisions);

  // Creating a decoder allocates its lists once (page faults dominate on a fresh heap);
  // decoding is timed apart from it.
  double create = 1e9, dec[2] = {1e9, 1e9};
  for (int mode = 0; mode < 2; ++mode)
    for (int r = 0; r < repeats; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      auto d = ZerotreeDecoder::create(h, baseRoots(h));
      create = std::min(create, seconds(t0));
      t0 = std::chrono::steady_clock::now();
      if (mode == 0) {
        (void)d->feed(s.bytes);
      } else {
        for (size_t at = 0; at < s.bytes.size(); at += 1400)
          (void)d->feed(s.bytes.data() + at, std::min<size_t>(1400, s.bytes.size() - at));
      }
      if (!d->finish().ok() || !d->done()) std::printf("decode FAILED\n");
      dec[mode] = std::min(dec[mode], seconds(t0));
    }
  std::printf("  %u coefficients, %zu bytes (%.2f bits/coefficient), %.0f decisions\n", coefficientCount(h),
              s.bytes.size(), 8.0 * s.bytes.size() / coefficientCount(h), decisions);
  std::printf("  encode          %7.2f ms  %6.2f MB/s  %6.1f M decisions/s (all of it: set maxima, lists)\n", enc * 1e3,
              mb / enc, decisions / enc / 1e6);
  std::printf("  decoder create  %7.2f ms\n", create * 1e3);
  std::printf("  decode, whole   %7.2f ms  %6.2f MB/s  %6.1f M decisions/s\n", dec[0] * 1e3, mb / dec[0],
              decisions / dec[0] / 1e6);
  std::printf("  decode, 1400 B pieces %7.2f ms  %6.2f MB/s  %6.1f M decisions/s\n", dec[1] * 1e3, mb / dec[1],
              decisions / dec[1] / 1e6);
}

// Area under the estimated error curve in dB over log-spaced byte budgets: a single number
// to compare orderings (higher is better).
double meanDb(const ZerotreeStream& s, double energy) {
  double sum = 0;
  int n = 0;
  for (double budget = 64; budget <= s.bytes.size(); budget *= 1.25, ++n) {
    double e = s.points.front().error;
    for (const auto& p : s.points)
      if (p.bytes <= budget) e = p.error;
    sum += 10 * std::log10(energy / std::max(e, 1e-300));
  }
  return n ? sum / n : 0;
}

void sizes(const char* name, const Hierarchy& h, const std::vector<Vec3>& details, const QuantizerParams& p) {
  const QuantizedDetails q = quantizeOrDie(h, details, p);
  const double energy = encodeOrDie(h, q).points.front().error;
  std::printf("  %-34s", name);
  const ZerotreeOptions variants[] = {{},
                                      {PassOrder::kPassMajor, ContextMode::kPerKind, 512},
                                      {PassOrder::kPassMajor, ContextMode::kSingle, 512},
                                      {PassOrder::kComponentMajor, ContextMode::kFull, 512}};
  size_t full = 0;
  for (const ZerotreeOptions& o : variants) {
    const ZerotreeStream s = encodeOrDie(h, q, o);
    if (!full) full = s.bytes.size();
    std::printf(" %8zu B %5.2f b/c %+5.1f%% %5.1f dB |", s.bytes.size(), 8.0 * s.bytes.size() / coefficientCount(h),
                100.0 * (double(s.bytes.size()) / full - 1), meanDb(s, energy));
  }
  std::printf("\n");
}

void rateDistortion(const TriMesh& original, const Hierarchy& h, const std::vector<Vec3>& base,
                    const std::vector<Vec3>& details, double diagonal) {
  std::printf(
      "\nRate-distortion, bunny, tangent step diagonal/2^19 (PSNR dB of the symmetric RMS\n"
      "distance of decoded prefixes; columns: bytes)\n");
  const double budgets[] = {500, 1000, 2000, 4000, 8000, 16000, 32000, 64000};
  std::printf("  %-28s", "variant");
  for (double b : budgets) std::printf(" %7.0f", b);
  std::printf("   full\n");
  MetricOptions mo;
  mo.samples = 400000;
  for (int shift = 0; shift <= 3; ++shift)
    for (int order = 0; order < 2; ++order) {
      QuantizerParams p;
      p.step = diagonal * std::ldexp(1.0, -19);  // fine: the prefixes are what we compare
      p.normalShift = shift;
      const QuantizedDetails q = quantizeOrDie(h, details, p);
      ZerotreeOptions o;
      o.order = PassOrder(order);
      const ZerotreeStream s = encodeOrDie(h, q, o);
      char label[64];
      std::snprintf(label, sizeof label, "shift %d %s", shift, order ? "component-major" : "pass-major");
      std::printf("  %-28s", label);
      for (double b : budgets) {
        const size_t n = std::min<size_t>(size_t(b), s.bytes.size());
        auto d = ZerotreeDecoder::create(h, baseRoots(h));
        (void)d->feed(s.bytes.data(), n);
        if (n == s.bytes.size()) (void)d->finish();
        std::vector<Vec3> rec;
        d->view().dequantized(p, &rec);
        auto dist = surfaceDistance(original, midpointSynthesis(h, base, rec), mo);
        std::printf(" %7.2f", dist.ok() ? dist->psnr : -1.0);
      }
      std::printf("   %zu B\n", s.bytes.size());
    }
}

}  // namespace

int main(int argc, char** argv) {
  const bool rd = argc > 1 && std::strcmp(argv[1], "--rd") == 0;
  const TriMesh octa = test::octahedron();
  const Hierarchy h = test::hierarchyOf(octa, 7);
  QuantizerParams params;
  const auto laplace = test::randomDetails(h, test::Shape::kLaplace, 0.01, 1);
  std::printf("bench_coding: octahedron level 7, %u faces, %u coefficients\n", h.faceCount(7), coefficientCount(h));
  std::printf("(reproduce: ./build/tests/coding/bench_coding [--speed|--sizes|--rd])\n");
  const bool sizesOnly = argc > 1 && std::strcmp(argv[1], "--sizes") == 0;
  for (double step : {1e-3, 1e-4, 1e-5}) {
    if (sizesOnly) break;
    std::printf("Speed, Laplacian details (scale 0.01 * 2^-j, normal x4), step %g:\n", step);
    params.step = step;
    speed(h, laplace, params);
  }
  const auto surface = test::surfaceDetails(h, octa.positions);
  params.step = 1e-4;
  if (!sizesOnly) {
    std::printf("Speed, bumpy-sphere details (step 1e-4):\n");
    speed(h, surface, params);
  }

  if (argc > 1 && std::strcmp(argv[1], "--speed") == 0) return 0;
  std::printf("\nStream sizes: full contexts | one model per kind | one model | component-major\n");
  params.step = 1e-3;
  sizes("octahedron L7 Laplace", h, laplace, params);
  sizes("octahedron L7 Laplace sparse", h, test::randomDetails(h, test::Shape::kLaplace, 0.002, 2), params);
  params.step = 1e-4;
  sizes("octahedron L7 bumpy sphere", h, surface, params);

  TriMesh bunny;
  const std::string path = std::string(PATCHWAVE_SHARED_DATA) + "/bunny_sgim_sr7.ply";
  if (!readPly(path, &bunny)) {
    std::printf("(no %s: real-data figures skipped)\n", path.c_str());
    return 0;
  }
  auto sr = detectSubdivision(bunny, 7);
  if (!sr.ok() || sr->levels != 7) {
    std::printf("bunny: no 7-level structure found\n");
    return 1;
  }
  const Hierarchy hb = test::hierarchyOf(
      TriMesh{{sr->positions.begin(), sr->positions.begin() + sr->baseVertexCount}, sr->baseFaces}, 7);
  const auto real = midpointAnalysis(hb, sr->positions);
  const double diagonal = boundingBox(bunny.positions).diagonal();
  for (int bits = 10; bits <= 19; bits += 3) {
    params.step = diagonal * std::ldexp(1.0, -bits);
    char label[64];
    std::snprintf(label, sizeof label, "bunny sgim7 midpoint, step d/2^%d", bits);
    sizes(label, hb, real, params);
  }
  params.step = diagonal * std::ldexp(1.0, -13);
  if (!sizesOnly) {
    std::printf("Speed, bunny details (step diagonal/2^13):\n");
    speed(hb, real, params);
  }
  if (rd)
    rateDistortion(bunny, hb, {sr->positions.begin(), sr->positions.begin() + sr->baseVertexCount}, real, diagonal);
  return 0;
}
