// Area sampling and the parallel distance driver behind patchwave/metric.h.
//
// Determinism: the samples are cut into chunks of a fixed size that does not depend on
// the thread count, each chunk is measured by one thread from its own start (the BVH
// hint included), and the chunk sums are added in chunk order. Any thread count thus
// performs the very same floating-point operations.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <thread>

#include <Eigen/Geometry>

#include "core/parallel.h"
#include "metric/bvh.h"
#include "patchwave/metric.h"

namespace patchwave {

namespace {

using metric::TriangleBvh;

constexpr size_t kChunkSize = 4096;
// A sanity bound per surface: at ~1 us a query, more would take an hour.
constexpr double kMaxSamples = 4e9;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Checks what every query relies on: faces, indices in range, finite positions.
Status checkSurface(const TriMesh& mesh, const std::string& role) {
  if (mesh.triangles.empty()) return InvalidArgument("surface distance: " + role + " has no faces");
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if (!mesh.positions[v].allFinite()) {
      return InvalidArgument("surface distance: " + role + " vertex " + std::to_string(v) + " is not finite");
    }
  }
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    for (uint32_t v : mesh.triangles[f]) {
      if (v >= mesh.positions.size()) {
        return InvalidArgument("surface distance: " + role + " face " + std::to_string(f) + " refers to vertex " +
                               std::to_string(v) + " of " + std::to_string(mesh.positions.size()));
      }
    }
  }
  return Status::Ok();
}

// Where the area samples of one surface go: face f holds samples
// [firstSample[f], firstSample[f + 1]).
struct SampleLayout {
  std::vector<double> area;
  std::vector<size_t> firstSample;
  double totalArea = 0;
  size_t total() const { return firstSample.back(); }
};

std::vector<double> faceAreas(const TriMesh& mesh) {
  std::vector<double> area(mesh.triangles.size());
  for (size_t f = 0; f < area.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3& a = mesh.positions[t[0]];
    area[f] = 0.5 * (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a).norm();
  }
  return area;
}

// Samples in proportion to area, rounded with error diffusion so that the total matches
// `target`. A face of zero area gets none. A face whose share is below one sample gets
// exactly one, and the rest of the budget is spread over the other faces: letting the
// extra samples run up a debt instead would starve the faces after them (the rings next
// to a UV sphere's pole, say).
SampleLayout layoutSamples(std::vector<double> area, double totalArea, double target) {
  const double density = target / totalArea;
  size_t smallCount = 0;
  double smallArea = 0;
  for (double a : area) {
    if (a > 0 && density * a < 1) ++smallCount, smallArea += a;
  }
  const double restArea = totalArea - smallArea;
  const double restDensity = restArea > 0 ? std::max(0.0, target - double(smallCount)) / restArea : 0.0;

  SampleLayout layout;
  layout.firstSample.resize(area.size() + 1);
  double carry = 0;
  size_t next = 0;
  for (size_t f = 0; f < area.size(); ++f) {
    layout.firstSample[f] = next;
    if (!(area[f] > 0)) continue;
    if (density * area[f] < 1) {
      next += 1;
      continue;
    }
    const double wanted = restDensity * area[f] + carry;
    const size_t count = size_t(std::max(1.0, std::floor(wanted + 0.5)));
    carry = wanted - double(count);
    next += count;
  }
  layout.firstSample.back() = next;
  layout.area = std::move(area);
  layout.totalArea = totalArea;
  return layout;
}

// Barycentric weights (of b and c) of sample k of n in a triangle: the triangular van
// der Corput sequence. The base-4 digits of k, least significant first, pick one of the
// four midpoint-split children at each level (0 the central one, 1-3 the corners); the
// sample is the centroid of the cell reached at the first depth with 4^depth >= n. The
// first n samples are then spread over the cells of every level as evenly as integers
// allow, and a lone sample sits at the centroid.
Eigen::Vector2d stratifiedSample(size_t k, size_t n) {
  using P = Eigen::Vector2d;
  P c0(0, 0), c1(1, 0), c2(0, 1);
  for (size_t cells = 1; cells < n; cells *= 4, k >>= 2) {
    const P m01 = 0.5 * (c0 + c1), m12 = 0.5 * (c1 + c2), m20 = 0.5 * (c2 + c0);
    switch (k & 3) {
      case 0:
        c0 = m12, c1 = m20, c2 = m01;
        break;
      case 1:
        c1 = m01, c2 = m20;
        break;
      case 2:
        c0 = m01, c2 = m12;
        break;
      default:
        c0 = m20, c1 = m12;
        break;
    }
  }
  return (c0 + c1 + c2) / 3.0;
}

struct ChunkSums {
  double squared = 0;  // sum of weight * d^2
  double linear = 0;   // sum of weight * d
  double weight = 0;   // sum of weight (the area measured)
  size_t count = 0;    // samples measured
  double max = 0;
};

bool inside(const Box3* region, const Vec3& p) {
  return !region || ((p.array() >= region->min.array()).all() && (p.array() <= region->max.array()).all());
}

// One direction: samples of `from` measured against the BVH of the other surface; with a
// region, only the samples and vertices inside it. `progress` (may be empty): the share
// of the samples measured.
OneSidedDistance measure(const TriMesh& from, const SampleLayout& layout, const TriangleBvh& to, unsigned threads,
                         const Box3* region, const std::function<void(double)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  const size_t total = layout.total();
  std::vector<ChunkSums> sums((total + kChunkSize - 1) / kChunkSize);
  auto sampleChunk = [&](size_t chunk) {
    const size_t begin = chunk * kChunkSize, end = std::min(total, begin + kChunkSize);
    // The last face whose first sample is <= begin: it holds `begin`.
    size_t face = size_t(std::upper_bound(layout.firstSample.begin(), layout.firstSample.end(), begin) -
                         layout.firstSample.begin()) -
                  1;
    ChunkSums s;
    uint32_t hint = kNone;
    for (size_t i = begin; i < end; ++i) {
      while (i >= layout.firstSample[face + 1]) ++face;
      const size_t count = layout.firstSample[face + 1] - layout.firstSample[face];
      const Triangle& t = from.triangles[face];
      const Vec3& a = from.positions[t[0]];
      const Eigen::Vector2d w = stratifiedSample(i - layout.firstSample[face], count);
      const Vec3 p = a + w[0] * (from.positions[t[1]] - a) + w[1] * (from.positions[t[2]] - a);
      if (!inside(region, p)) continue;
      // Consecutive samples lie close together: the last answer bounds the next search.
      const metric::NearestHit hit = to.nearest(p, hint);
      hint = hit.face;
      const double d = std::sqrt(hit.squaredDistance);
      const double weight = layout.area[face] / double(count);
      s.squared += weight * hit.squaredDistance;
      s.linear += weight * d;
      s.weight += weight;
      ++s.count;
      s.max = std::max(s.max, d);
    }
    sums[chunk] = s;
  };
  std::function<void(size_t)> done;
  if (progress) done = [&](size_t count) { progress(double(count) / double(sums.size())); };
  forEachChunk(sums.size(), threads, sampleChunk, done);

  // Vertices count for the maximum only: they are where the distance between two
  // triangulations of nearby surfaces usually peaks.
  std::vector<char> referenced(from.positions.size(), 0);
  for (const Triangle& t : from.triangles) {
    for (uint32_t v : t) referenced[v] = 1;
  }
  const size_t referencedCount = size_t(std::count(referenced.begin(), referenced.end(), 1));
  std::vector<double> vertexMax((from.positions.size() + kChunkSize - 1) / kChunkSize, 0.0);
  forEachChunk(vertexMax.size(), threads, [&](size_t chunk) {
    const size_t begin = chunk * kChunkSize;
    const size_t end = std::min(from.positions.size(), begin + kChunkSize);
    uint32_t hint = kNone;
    double max = 0;
    for (size_t v = begin; v < end; ++v) {
      if (!referenced[v] || !inside(region, from.positions[v])) continue;
      const metric::NearestHit hit = to.nearest(from.positions[v], hint);
      hint = hit.face;
      max = std::max(max, std::sqrt(hit.squaredDistance));
    }
    vertexMax[chunk] = max;
  });

  ChunkSums all;
  for (const ChunkSums& s : sums) {
    all.squared += s.squared;
    all.linear += s.linear;
    all.weight += s.weight;
    all.count += s.count;
    all.max = std::max(all.max, s.max);
  }
  for (double m : vertexMax) all.max = std::max(all.max, m);

  OneSidedDistance result;
  // Without a region the measured area is the total, exactly as before.
  const double area = region ? all.weight : layout.totalArea;
  result.rms = area > 0 ? std::sqrt(all.squared / area) : 0.0;
  result.mean = area > 0 ? all.linear / area : 0.0;
  result.hausdorff = all.max;
  result.samples = all.count;
  result.vertices = referencedCount;
  result.seconds = secondsSince(start);
  return result;
}

// Builds the BVHs of two meshes, side by side when there are threads for it.
void buildTwo(const TriMesh& a, const TriMesh& b, unsigned threads, std::optional<TriangleBvh>& bvhA,
              std::optional<TriangleBvh>& bvhB) {
  std::thread helper;
  if (threads >= 2) {
    try {
      helper = std::thread([&] { bvhA.emplace(a); });
    } catch (const std::system_error&) {}
  }
  bvhB.emplace(b);
  if (helper.joinable()) {
    helper.join();
  } else {
    bvhA.emplace(a);
  }
}

}  // namespace

StatusOr<SurfaceDistance> surfaceDistance(const TriMesh& reference, const TriMesh& other,
                                          const MetricOptions& options) {
  PW_RETURN_IF_ERROR(checkSurface(reference, "reference mesh"));
  PW_RETURN_IF_ERROR(checkSurface(other, "other mesh"));
  if (!(options.step >= 0)) return InvalidArgument("surface distance: step must be >= 0");

  std::vector<double> areaA = faceAreas(reference), areaB = faceAreas(other);
  double totalA = 0, totalB = 0;
  for (double x : areaA) totalA += x;
  for (double x : areaB) totalB += x;
  if (!(totalA > 0)) return InvalidArgument("surface distance: reference mesh has zero area");
  if (!(totalB > 0)) return InvalidArgument("surface distance: other mesh has zero area");

  SurfaceDistance result;
  result.diagonal = boundingBox(reference.positions).diagonal();

  double targetA, targetB;
  if (options.step > 0) {
    const double cell = options.step * result.diagonal;
    targetA = totalA / (cell * cell);
    targetB = totalB / (cell * cell);
  } else {
    targetA = targetB =
        double(options.samples > 0 ? options.samples : 10 * std::max(reference.faceCount(), other.faceCount()));
  }
  if (!(targetA <= kMaxSamples && targetB <= kMaxSamples)) {
    return InvalidArgument("surface distance: more than " + std::to_string(size_t(kMaxSamples)) +
                           " samples per surface requested");
  }

  const unsigned threads = resolveThreads(options.threads);
  std::optional<TriangleBvh> bvhA, bvhB;
  const auto buildStart = std::chrono::steady_clock::now();
  buildTwo(reference, other, threads, bvhA, bvhB);
  result.buildSeconds = secondsSince(buildStart);

  const SampleLayout layoutA = layoutSamples(std::move(areaA), totalA, targetA);
  const SampleLayout layoutB = layoutSamples(std::move(areaB), totalB, targetB);
  const Box3* region = options.hasRegion ? &options.region : nullptr;
  if (region && (region->empty() || !region->min.allFinite() || !region->max.allFinite())) {
    return InvalidArgument("surface distance: the region is empty or not finite");
  }
  // Progress: the share of both directions' samples measured.
  const double shareA = double(layoutA.total()) / double(std::max<size_t>(1, layoutA.total() + layoutB.total()));
  std::function<void(double)> forward, backward;
  if (options.progress) {
    forward = [&](double f) { options.progress(shareA * f); };
    backward = [&](double f) { options.progress(shareA + (1 - shareA) * f); };
  }
  result.forward = measure(reference, layoutA, *bvhB, threads, region, forward);
  result.backward = measure(other, layoutB, *bvhA, threads, region, backward);
  if (region && (result.forward.samples == 0 || result.backward.samples == 0)) {
    return InvalidArgument(std::string("surface distance: the region holds no sample of the ") +
                           (result.forward.samples == 0 ? "reference" : "other") + " mesh");
  }
  result.rms = std::max(result.forward.rms, result.backward.rms);
  result.hausdorff = std::max(result.forward.hausdorff, result.backward.hausdorff);
  result.psnr =
      result.rms > 0 ? 20.0 * std::log10(result.diagonal / result.rms) : std::numeric_limits<double>::infinity();
  return result;
}

StatusOr<std::vector<double>> vertexDistances(const TriMesh& from, const TriMesh& to, unsigned threads) {
  PW_RETURN_IF_ERROR(checkSurface(to, "target mesh"));
  for (size_t v = 0; v < from.positions.size(); ++v) {
    if (!from.positions[v].allFinite()) {
      return InvalidArgument("surface distance: source vertex " + std::to_string(v) + " is not finite");
    }
  }
  const TriangleBvh bvh(to);
  std::vector<double> distance(from.positions.size());
  forEachChunk((distance.size() + kChunkSize - 1) / kChunkSize, resolveThreads(threads), [&](size_t chunk) {
    const size_t begin = chunk * kChunkSize;
    const size_t end = std::min(distance.size(), begin + kChunkSize);
    uint32_t hint = kNone;
    for (size_t v = begin; v < end; ++v) {
      const metric::NearestHit hit = bvh.nearest(from.positions[v], hint);
      hint = hit.face;
      distance[v] = std::sqrt(hit.squaredDistance);
    }
  });
  return distance;
}

}  // namespace patchwave
