// The remeshing pipeline (remesh.h): sizing, the stages in order, and the quality figures.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "hierarchy/hierarchy.h"
#include "metric/bvh.h"
#include "remesh/remesh_internal.h"

namespace patchwave {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Below this many base faces thin parts (legs, ears) get bases too coarse to pierce from.
constexpr size_t kMinBaseFaces = 200;
constexpr int kMaxDefaultLevels = 4;

// Finest-level vertices of L quadrisections of F0 faces: about F0 4^L / 2 (closed).
double srVertices(size_t baseFaces, int levels) { return 0.5 * double(baseFaces) * std::pow(4.0, levels); }

// measureRemesh, with the share of it done (the surface distance the first 80 %).
Status measure(const TriMesh& input, const SemiRegularMesh& sr, unsigned threads, RemeshReport* rep,
               const FractionSink& progress);

}  // namespace

RemeshSize chooseRemeshSize(size_t vertices, size_t faces, const RemeshOptions& o) {
  RemeshSize size;
  double target = std::max(1.0, o.vertexRatio) * double(vertices);
  if (o.maxVertices > 0) target = std::min(target, double(o.maxVertices));
  if (o.levels > 0 && o.baseFaces > 0) return {o.levels, o.baseFaces};
  if (o.baseFaces > 0) {
    size.baseFaces = o.baseFaces;
    size.levels = 1;
    while (size.levels < 8 && srVertices(o.baseFaces, size.levels + 1) <= target) ++size.levels;
    return size;
  }
  if (o.levels > 0) {
    size.levels = o.levels;
    size.baseFaces = size_t(std::max(4.0, 2.0 * target / std::pow(4.0, o.levels)));
  } else {
    size.levels = 1;
    size.baseFaces = size_t(std::max(4.0, 2.0 * target / 4.0));
    for (int l = kMaxDefaultLevels; l >= 1; --l) {
      const double f0 = 2.0 * target / std::pow(4.0, l);
      if (f0 >= double(kMinBaseFaces)) {
        size.levels = l;
        size.baseFaces = size_t(f0);
        break;
      }
    }
  }
  size.baseFaces = std::min(size.baseFaces, faces);
  return size;
}

StatusOr<SemiRegularMesh> remesh(const TriMesh& input, const RemeshOptions& options, RemeshReport* report) {
  RemeshReport local;
  RemeshReport& rep = report ? *report : local;
  rep = RemeshReport();
  StageProgress progress(options.progress);
  progress.start(Stage::kClean);
  auto t0 = std::chrono::steady_clock::now();
  auto cleaned = cleanMesh(input, {}, &rep.clean);
  if (!cleaned.ok()) return cleaned.status();
  const TriMesh& mesh = *cleaned;
  rep.inputVertices = mesh.positions.size();
  rep.inputFaces = mesh.triangles.size();
  rep.cleanSeconds = secondsSince(t0);

  const RemeshSize size = chooseRemeshSize(mesh.positions.size(), mesh.triangles.size(), options);
  rep.targetBaseFaces = size.baseFaces;
  progress.start(Stage::kBaseMesh);
  t0 = std::chrono::steady_clock::now();
  const remeshing::BaseMesh base = remeshing::decimate(mesh, size.baseFaces, progress.fractions());
  rep.decimateSeconds = secondsSince(t0);
  rep.baseVertices = base.inputVertex.size();
  rep.baseFaces = base.faces.size();

  // The decimator may stop above its target (topology, fold-overs): keep the cap.
  int levels = size.levels;
  if (options.maxVertices > 0)
    while (levels > 1 && srVertices(base.faces.size(), levels) > double(options.maxVertices)) --levels;
  rep.levels = levels;

  progress.start(Stage::kLevels);
  t0 = std::chrono::steady_clock::now();
  auto sr = remeshing::resample(mesh, base, levels, &rep, progress.fractions());
  if (!sr.ok()) return sr.status();
  rep.resampleSeconds = secondsSince(t0);
  if (options.maxVertices > 0 && sr->positions.size() > options.maxVertices)
    return InvalidArgument("--max-vertices " + std::to_string(options.maxVertices) +
                           " is below what one level over the smallest base this mesh allows gives (" +
                           std::to_string(sr->positions.size()) + " vertices)");
  if (options.measure) {
    progress.start(Stage::kMeasure);
    t0 = std::chrono::steady_clock::now();
    PW_RETURN_IF_ERROR(measure(input, *sr, options.threads, &rep, progress.fractions()));
    rep.measureSeconds = secondsSince(t0);
    // Topology is judged against the cleaned input (what was meant to be kept).
    rep.inputTopology = analyzeTopology(mesh);
    const TopologyStats& a = rep.inputTopology;
    const TopologyStats& b = rep.outputTopology;
    rep.topologyPreserved = b.manifold() && b.consistentlyOriented() && a.genus == b.genus &&
                            a.boundaryLoops == b.boundaryLoops && a.components == b.components;
  }
  progress.finish();
  return sr;
}

Status measureRemesh(const TriMesh& input, const SemiRegularMesh& sr, unsigned threads, RemeshReport* rep) {
  return measure(input, sr, threads, rep, {});
}

namespace {

Status measure(const TriMesh& input, const SemiRegularMesh& sr, unsigned threads, RemeshReport* rep,
               const FractionSink& progress) {
  auto tri = toTriMesh(sr);
  if (!tri.ok()) return tri.status();
  MetricOptions mo;
  mo.threads = threads;
  mo.progress = partOf(progress, 0.0, 0.8);
  auto distance = surfaceDistance(input, *tri, mo);
  if (!distance.ok()) return distance.status();
  rep->distance = *distance;

  auto h = Hierarchy::build(sr.baseVertexCount, sr.baseFaces, sr.levels);
  if (!h.ok()) return h.status();
  WaveletOptions wo;
  wo.filter = WaveletFilter::kButterfly;
  wo.localFrame = true;
  rep->details = detailStatistics(*h, analyze(*h, sr.positions, wo));

  const auto& p = sr.positions;
  double minAngle = 180;
  size_t slivers = 0;
  for (const Triangle& t : tri->triangles) {
    const double faceMin = remeshing::smallestAngle(p[t[0]], p[t[1]], p[t[2]]);
    minAngle = std::min(minAngle, faceMin);
    slivers += faceMin < remeshing::kSliverDegrees;
  }
  rep->minAngleDegrees = minAngle;
  rep->sliverShare = tri->triangles.empty() ? 0.0 : double(slivers) / double(tri->triangles.size());

  rep->flippedVsParent = 0;
  for (int j = 0; j < sr.levels; ++j) {
    const auto& parents = h->faces(j);
    const auto& children = h->faces(j + 1);
    for (uint32_t f = 0; f < parents.size(); ++f) {
      const Triangle& q = parents[f];
      const Vec3 np = (p[q[1]] - p[q[0]]).cross(p[q[2]] - p[q[0]]);
      for (int k = 0; k < 4; ++k) {
        const Triangle& c = children[4 * f + k];
        const Vec3 nc = (p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]);
        if (!(nc.dot(np) > 0)) ++rep->flippedVsParent;
      }
    }
  }

  // Against the input: its smooth normal at the point nearest each face's centroid.
  rep->flippedVsInput = 0;
  {
    const metric::TriangleBvh bvh(input);
    const std::vector<Vec3> inputNormals = remeshing::smoothVertexNormals(input);
    uint32_t hint = kNone;
    for (size_t f = 0; f < tri->triangles.size(); ++f) {
      if (progress) progress(0.8 + 0.2 * double(f) / double(tri->triangles.size()));
      const Triangle& t = tri->triangles[f];
      rep->flippedVsInput += remeshing::facingInput(bvh, input, inputNormals, p[t[0]], p[t[1]], p[t[2]], &hint) < 0;
    }
  }
  rep->outputTopology = analyzeTopology(*tri);
  return Status::Ok();
}

}  // namespace

}  // namespace patchwave
