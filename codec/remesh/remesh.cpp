// The remeshing pipeline (remesh.h): sizing, the stages in order, and the quality figures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "core/edge_key.h"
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

// The input's normals the flip count judges by: each side of a crease its own, as the
// resampler judges them.
std::vector<Vec3> inputCornerNormals(const TriMesh& input, double creaseAngleDegrees) {
  return remeshing::smoothCornerNormals(input, remeshing::findCreases(input, creaseAngleDegrees));
}

// measureRemesh, with the share of it done (the surface distance the first 80 %) and the
// input's corner normals (inputCornerNormals) given.
Status measure(const TriMesh& input, const std::vector<Vec3>& inputNormals, const SemiRegularMesh& sr, unsigned threads,
               RemeshReport* rep, const FractionSink& progress);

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

namespace {

// The crease flag of every base edge of `h` from the base's crease edges (vertex pairs).
std::vector<uint8_t> creaseFlags(const Hierarchy& h, const std::vector<std::array<uint32_t, 2>>& creaseEdges) {
  std::vector<uint8_t> flags(h.edgeCount(0), 0);
  if (creaseEdges.empty()) return flags;
  std::vector<uint64_t> keys;
  for (const auto& c : creaseEdges) keys.push_back(edgeKey(c[0], c[1]));
  std::sort(keys.begin(), keys.end());
  for (uint32_t e = 0; e < flags.size(); ++e)
    flags[e] = std::binary_search(keys.begin(), keys.end(), edgeKey(h.edge(0, e).vertex[0], h.edge(0, e).vertex[1]));
  return flags;
}

// The sizes the sizing loop may try, first the one `options` asks for, then twice the
// vertices each time up to maxVertexRatio, at most maxFaces faces (the first always).
// Growth keeps the first try's levels and grows the base while the base stays below half
// the input's faces: a finer base leaves fewer places where piercing from a coarse one
// fails (a CAD part's edges, thin parts), deeper levels over the same base do not.
std::vector<RemeshSize> sizesToTry(const TriMesh& mesh, const RemeshOptions& options, std::vector<double>* ratios) {
  RemeshOptions o = options;
  std::vector<RemeshSize> sizes{chooseRemeshSize(mesh.positions.size(), mesh.triangles.size(), o)};
  ratios->assign(1, o.vertexRatio);
  const bool sized = options.levels > 0 && options.baseFaces > 0;
  if (sized || !(options.targetPsnr > 0) || !options.measure) return sizes;
  if (options.baseFaces == 0) o.levels = sizes[0].levels;
  while (o.vertexRatio < options.maxVertexRatio) {
    o.vertexRatio = std::min(2 * o.vertexRatio, options.maxVertexRatio);
    RemeshSize next = chooseRemeshSize(mesh.positions.size(), mesh.triangles.size(), o);
    if (options.levels == 0 && options.baseFaces == 0 && 2 * next.baseFaces > mesh.triangles.size()) {
      RemeshOptions deeper = o;
      deeper.levels = 0;
      next = chooseRemeshSize(mesh.positions.size(), mesh.triangles.size(), deeper);
    }
    if ((next.baseFaces << (2 * next.levels)) > options.maxFaces) break;
    if (next.levels == sizes.back().levels && next.baseFaces <= sizes.back().baseFaces) break;  // no bigger
    sizes.push_back(next);
    ratios->push_back(o.vertexRatio);
  }
  return sizes;
}

// One try: resamples `base` `levels` times and measures the result (the stages levels
// and measure of `progress`). `inputNormals`: the input's corner normals, found by the
// first try that measures and kept for the others.
StatusOr<SemiRegularMesh> remeshOnce(const TriMesh& input, const TriMesh& mesh, const remeshing::BaseMesh& base,
                                     const remeshing::CreaseChains& creases, int levels, const RemeshOptions& options,
                                     StageProgress* progress, RemeshReport* rep, std::vector<Vec3>* inputNormals) {
  rep->baseVertices = base.inputVertex.size();
  rep->baseFaces = base.faces.size();
  rep->baseCreaseEdges = base.creases.size();
  // The decimator may stop above its target (topology, fold-overs, a noisy input's
  // creases): keep the caps, fewer levels over the larger base.
  if (options.maxVertices > 0)
    while (levels > 1 && srVertices(base.faces.size(), levels) > double(options.maxVertices)) --levels;
  while (levels > 1 && (base.faces.size() << (2 * levels)) > options.maxFaces) --levels;
  rep->levels = levels;
  progress->start(Stage::kLevels);
  auto t0 = std::chrono::steady_clock::now();
  auto sr =
      remeshing::resample(mesh, base, levels, creases, rep, progress->fractions(), {options.fit, options.threads});
  if (!sr.ok()) return sr.status();
  for (const remeshing::CreaseSpan& c : base.creases) sr->creaseEdges.push_back({c.a, c.b});
  rep->resampleSeconds = secondsSince(t0);
  if (options.maxVertices > 0 && sr->positions.size() > options.maxVertices)
    return InvalidArgument("--max-vertices " + std::to_string(options.maxVertices) +
                           " is below what one level over the smallest base this mesh allows gives (" +
                           std::to_string(sr->positions.size()) + " vertices)");
  if (options.measure) {
    progress->start(Stage::kMeasure);
    t0 = std::chrono::steady_clock::now();
    if (inputNormals->empty()) *inputNormals = inputCornerNormals(input, options.creaseAngleDegrees);
    PW_RETURN_IF_ERROR(measure(input, *inputNormals, *sr, options.threads, rep, progress->fractions()));
    rep->measureSeconds = secondsSince(t0);
    // Topology is judged against the cleaned input (what was meant to be kept).
    rep->inputTopology = analyzeTopology(mesh);
    const TopologyStats& a = rep->inputTopology;
    const TopologyStats& b = rep->outputTopology;
    rep->topologyPreserved = b.manifold() && b.consistentlyOriented() && a.genus == b.genus &&
                             a.boundaryLoops == b.boundaryLoops && a.components == b.components;
  }
  return sr;
}

char* formatDb(char* buffer, size_t size, double db) {
  std::snprintf(buffer, size, "%.2f dB", db);
  return buffer;
}

// The report's line on what sizing chose and why.
std::string sizingNote(const RemeshReport& rep, size_t chosen, const RemeshOptions& o, bool capped) {
  char psnr[32], target[32];
  formatDb(psnr, sizeof psnr, rep.tries[chosen].psnr);
  formatDb(target, sizeof target, o.targetPsnr);
  const std::string tries = std::to_string(rep.tries.size()) + (rep.tries.size() == 1 ? " try" : " tries");
  if (!(o.targetPsnr > 0) || !o.measure || (o.levels > 0 && o.baseFaces > 0)) return "sized as asked";
  if (rep.tries[chosen].psnr >= o.targetPsnr)
    return std::string(psnr) + " meets the " + target + " target (" + tries + ")";
  const size_t last = rep.tries.size() - 1;
  if (last > 0 && rep.tries[last].psnr < rep.tries[last - 1].psnr + kMinSizingGain)
    return std::string(psnr) + ", below the " + target + " target: more vertices stopped paying (" + tries + ")";
  return std::string(psnr) + ", below the " + target + " target: " +
         (capped ? "the size cap is reached"
                 : "at " + std::to_string(int(o.maxVertexRatio)) + "x the input's vertices") +
         " (" + tries + ")";
}

}  // namespace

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

  std::vector<double> ratios;
  const std::vector<RemeshSize> sizes = sizesToTry(mesh, options, &ratios);
  std::vector<size_t> targets;
  for (const RemeshSize& size : sizes) targets.push_back(size.baseFaces);
  progress.start(Stage::kBaseMesh);
  t0 = std::chrono::steady_clock::now();
  const remeshing::CreaseChains creases = remeshing::findCreases(mesh, options.creaseAngleDegrees);
  rep.creaseChains = creases.chains.size();
  rep.creaseVertices = creases.creaseVertices;
  const std::vector<remeshing::BaseMesh> bases =
      remeshing::decimate(mesh, targets, creases, options.parametrize, progress.fractions(), options.baseErrorBound);
  const double decimateSeconds = secondsSince(t0);

  std::optional<SemiRegularMesh> best;
  RemeshReport bestReport;
  std::vector<Vec3> inputNormals;
  size_t chosen = 0;
  for (size_t i = 0; i < sizes.size(); ++i) {
    // A decimator stopped by its constraints gives a later try the same base again.
    if (i > 0 && sizes[i].levels == sizes[i - 1].levels && bases[i].faces.size() == bases[i - 1].faces.size()) break;
    RemeshReport attempt = rep;
    attempt.targetBaseFaces = sizes[i].baseFaces;
    attempt.decimateSeconds = decimateSeconds;
    attempt.resampleSeconds = 0;
    attempt.measureSeconds = 0;
    auto sr = remeshOnce(input, mesh, bases[i], creases, sizes[i].levels, options, &progress, &attempt, &inputNormals);
    if (!sr.ok()) return sr.status();
    rep.tries.push_back({attempt.levels, attempt.baseFaces, sr->positions.size(), ratios[i], attempt.distance.psnr});
    rep.resampleSeconds += attempt.resampleSeconds;  // every try's time counts
    rep.measureSeconds += attempt.measureSeconds;
    if (!best || attempt.distance.psnr > bestReport.distance.psnr) {
      best = std::move(sr).value();
      bestReport = attempt;
      chosen = i;
    }
    if (!(attempt.distance.psnr < options.targetPsnr)) break;
    if (i > 0 && attempt.distance.psnr < rep.tries[i - 1].psnr + kMinSizingGain) break;
  }
  const bool capped = sizes.size() < 2 || ratios.back() < options.maxVertexRatio;
  bestReport.tries = rep.tries;
  bestReport.resampleSeconds = rep.resampleSeconds;
  bestReport.measureSeconds = rep.measureSeconds;
  rep = bestReport;
  rep.sizing = sizingNote(rep, chosen, options, capped);
  progress.finish();
  return std::move(*best);
}

Status measureRemesh(const TriMesh& input, const SemiRegularMesh& sr, unsigned threads, RemeshReport* rep,
                     double creaseAngleDegrees) {
  return measure(input, inputCornerNormals(input, creaseAngleDegrees), sr, threads, rep, {});
}

namespace {

Status measure(const TriMesh& input, const std::vector<Vec3>& inputNormals, const SemiRegularMesh& sr, unsigned threads,
               RemeshReport* rep, const FractionSink& progress) {
  auto tri = toTriMesh(sr);
  if (!tri.ok()) return tri.status();
  MetricOptions mo;
  mo.threads = threads;
  // The metric's default (10 per face of the finer surface) up to kMaxRemeshSamples: a
  // million-face input would otherwise take 25 million queries a direction, for a PSNR
  // that three million pin down to a few hundredths of a dB.
  mo.samples = std::min<size_t>(10 * std::max(input.triangles.size(), tri->triangles.size()), kMaxRemeshSamples);
  mo.progress = partOf(progress, 0.0, 0.8);
  auto distance = surfaceDistance(input, *tri, mo);
  if (!distance.ok()) return distance.status();
  rep->distance = *distance;

  auto h = Hierarchy::build(sr.baseVertexCount, sr.baseFaces, sr.levels);
  if (!h.ok()) return h.status();
  PW_RETURN_IF_ERROR(h->markCreases(creaseFlags(*h, sr.creaseEdges)));  // the codec's predictions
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
