// The encoder: base through Draco, details through the wavelet transform and one
// embedded zerotree stream, a rate target met by cutting the stream, and a truncation
// table calibrated against the measured surface distance.
#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "coding/draco_base.h"
#include "core/byte_io.h"
#include "core/disjoint_sets.h"
#include "core/crc32.h"
#include "patchwave/coding.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/metric.h"
#include "patchwave/patches.h"
#include "patchwave/segment.h"

namespace patchwave {
namespace {

constexpr size_t kCalibrationPoints = 6;

struct Calibration {
  // Measured RMS^2 / estimated error at increasing stream lengths.
  std::vector<double> bytes, ratio;
  double rms(double atBytes, double error) const {
    if (bytes.empty()) return std::sqrt(error);
    size_t i = 0;
    while (i + 1 < bytes.size() && bytes[i + 1] <= atBytes) ++i;
    double r = ratio[i];
    if (i + 1 < bytes.size() && atBytes > bytes[i]) {  // interpolate in log-log
      const double t = std::log(atBytes / bytes[i]) / std::log(bytes[i + 1] / bytes[i]);
      r = std::exp(std::log(ratio[i]) * (1 - t) + std::log(ratio[i + 1]) * t);
    }
    return std::sqrt(std::max(0.0, r * error));
  }
};

double psnrOf(double diagonal, double rms) {
  return rms > 0 ? 20.0 * std::log10(diagonal / rms) : std::numeric_limits<double>::infinity();
}

// A stream as the bundle holds it: its zerotree header goes to the index record, the
// chunk (stream.bytes, points in chunk bytes) is what follows it.
struct CodedStream {
  std::shared_ptr<const CoefficientTree> tree;
  std::array<uint8_t, ZerotreeDecoder::kHeaderSize> header{};
  ZerotreeStream stream;
  QuantizerParams params;
};

// The surface a decoder gets from the first grant[s] bytes of every stream s.
StatusOr<TriMesh> decodeGrants(const Hierarchy& h, const PatchLayout& layout, const std::vector<Vec3>& base,
                               const std::vector<CodedStream>& streams, const std::vector<uint64_t>& grant,
                               const std::vector<WaveletFilter>& filters) {
  std::vector<Vec3> details(coefficientCount(h), Vec3::Zero());
  for (size_t s = 0; s < streams.size(); ++s) {
    if (grant[s] == 0) continue;
    auto decoder = ZerotreeDecoder::create(streams[s].tree, streams[s].header);
    if (!decoder.ok()) return decoder.status();
    PW_RETURN_IF_ERROR(decoder->feed(streams[s].stream.bytes.data(), size_t(grant[s])));
    if (grant[s] == streams[s].stream.bytes.size()) PW_RETURN_IF_ERROR(decoder->finish());
    decoder->view().scatter(streams[s].params, &details);
  }
  TriMesh m;
  m.positions = synthesizePatches(h, layout, base, details, filters);
  m.triangles = h.faces(h.levels());
  return m;
}

// Estimated error of a stream given its first `bytes` bytes: between two of its points,
// interpolated in bytes (a pass decoded in part has lowered the error in part).
double errorAt(const std::vector<TruncationPoint>& points, uint64_t bytes) {
  if (bytes <= points.front().bytes) return points.front().error;
  for (size_t i = 1; i < points.size(); ++i) {
    if (points[i].bytes < bytes) continue;
    const TruncationPoint &a = points[i - 1], &b = points[i];
    const double t = b.bytes > a.bytes ? double(bytes - a.bytes) / double(b.bytes - a.bytes) : 1.0;
    return a.error + (b.error - a.error) * t;
  }
  return points.back().error;
}

// Bounding box and normal cone of a set of faces of the finest level.
void describeFaces(const std::vector<Vec3>& p, const std::vector<Triangle>& faces, const std::vector<uint32_t>& which,
                   StreamRecord* r) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo, sum = Vec3::Zero();
  std::vector<Vec3> normals;
  for (const uint32_t f : which) {
    const Triangle& t = faces[f];
    for (const uint32_t v : t) {
      lo = lo.cwiseMin(p[v]);
      hi = hi.cwiseMax(p[v]);
    }
    Vec3 n = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
    if (n.norm() > 0) normals.push_back(n.normalized());
    sum += n;
  }
  if (which.empty()) lo = hi = Vec3::Zero();
  // Rounded outward: the viewer culls with the box, it must hold the surface.
  for (int a = 0; a < 3; ++a) {
    r->boxMin[a] = float(lo[a]);
    if (double(r->boxMin[a]) > lo[a]) r->boxMin[a] = std::nextafter(r->boxMin[a], -HUGE_VALF);
    r->boxMax[a] = float(hi[a]);
    if (double(r->boxMax[a]) < hi[a]) r->boxMax[a] = std::nextafter(r->boxMax[a], HUGE_VALF);
  }
  r->coneCos = -1;
  if (sum.norm() > 0) {
    const Vec3 axis = sum.normalized();
    double c = 1;
    for (const Vec3& n : normals) c = std::min(c, n.dot(axis));
    for (int a = 0; a < 3; ++a) r->coneAxis[a] = float(axis[a]);
    // 2e-4 rad wider than the normals need: more than the index's rounding slack.
    const double angle = std::acos(std::clamp(c, -1.0, 1.0)) + 2e-4;
    r->coneCos = angle >= M_PI ? -1.0f : float(std::max(-1.0, std::cos(angle) - 1e-7));
  }
}

// Patches merged where neighbours chose the same filter (connected through seams whose
// two sides agree): patchOf maps old patches to new ones, numbered by their first old
// patch; a merged patch keeps its cluster when all its parts share it.
struct AdaptiveMerge {
  std::vector<uint32_t> patchOf;
  std::vector<uint8_t> clusters;
  std::vector<WaveletFilter> filters;
};
AdaptiveMerge mergeAlike(const PatchLayout& layout, const std::vector<WaveletFilter>& filters,
                         const std::vector<uint8_t>& clusters) {
  const uint32_t P = layout.patchCount();
  DisjointSets alike(P);
  for (uint32_t s = 0; s < layout.seamCount(); ++s) {
    const auto [a, b] = layout.seam(s).patch;
    if (filters[a] == filters[b]) alike.unite(a, b);
  }
  AdaptiveMerge m;
  m.patchOf.assign(P, kNone);
  std::vector<uint32_t> idOfRoot(P, kNone);
  for (uint32_t p = 0; p < P; ++p) {
    const uint32_t r = alike.find(p);
    if (idOfRoot[r] == kNone) {
      idOfRoot[r] = uint32_t(m.filters.size());
      m.filters.push_back(filters[p]);
      m.clusters.push_back(clusters[p]);
    } else if (m.clusters[idOfRoot[r]] != clusters[p]) {
      m.clusters[idOfRoot[r]] = 255;
    }
    m.patchOf[p] = idOfRoot[r];
  }
  return m;
}

}  // namespace

StatusOr<std::vector<uint8_t>> encodeBundle(const SemiRegularMesh& sr, const EncodeOptions& o,
                                            EncodeReport* report) {
  EncodeReport local;
  EncodeReport& rep = report ? *report : local;
  rep = EncodeReport{};
  const int targets = (o.targetBytes > 0) + (o.targetBpv > 0) + (o.targetPsnr > 0);
  if (targets > 1) return InvalidArgument("give at most one of bytes, bits per vertex and PSNR");
  if (!(o.relativeStep > 0) || o.relativeStep > 1) return InvalidArgument("relative step must be in (0, 1]");
  if (sr.levels < 1) return InvalidArgument("the mesh has no subdivision levels to code");

  // 1. Base through Draco. Its decoded form (order and quantised positions) is the base
  //    of everything after it, so the details correct the quantisation error too.
  TriMesh base;
  base.positions.assign(sr.positions.begin(), sr.positions.begin() + sr.baseVertexCount);
  base.triangles = sr.baseFaces;
  auto encodedBase = encodeBaseMesh(base, {o.basePositionBits, 0});
  if (!encodedBase.ok()) return encodedBase.status();
  auto coded = renumberOntoBase(sr, sr.baseVertexCount, encodedBase->decoded.triangles,
                                encodedBase->originalVertex);
  if (!coded.ok()) return coded.status();
  std::vector<Vec3> positions = std::move(coded->positions);
  std::copy(encodedBase->decoded.positions.begin(), encodedBase->decoded.positions.end(), positions.begin());
  auto built = Hierarchy::build(sr.baseVertexCount, encodedBase->decoded.triangles, sr.levels);
  if (!built.ok()) return built.status();
  const Hierarchy& h = *built;

  const Box3 box = boundingBox(sr.positions);
  const double diagonal = box.diagonal();

  // 2. Patches: the partition of the (Draco-ordered) base faces.
  std::vector<uint32_t> facePatch(h.faceCount(0), 0);
  std::vector<uint8_t> clusterOfPatch{255};
  if (o.partition) {
    if (o.partition->size() != sr.baseFaces.size())
      return InvalidArgument("partition: " + std::to_string(o.partition->size()) + " patch ids for " +
                             std::to_string(sr.baseFaces.size()) + " base faces");
    // Draco reorders faces: match them by their (original) vertex sets.
    std::map<std::array<uint32_t, 3>, uint32_t> faceOf;
    for (uint32_t f = 0; f < sr.baseFaces.size(); ++f) {
      std::array<uint32_t, 3> key = sr.baseFaces[f];
      std::sort(key.begin(), key.end());
      faceOf[key] = f;
    }
    uint32_t count = 0;
    for (uint32_t f = 0; f < h.faceCount(0); ++f) {
      std::array<uint32_t, 3> key;
      for (int k = 0; k < 3; ++k) key[k] = encodedBase->originalVertex[h.faces(0)[f][k]];
      std::sort(key.begin(), key.end());
      auto it = faceOf.find(key);
      if (it == faceOf.end()) return InvalidArgument("partition: a coded base face has no original");
      facePatch[f] = (*o.partition)[it->second];
      count = std::max(count, facePatch[f] + 1);
    }
    clusterOfPatch.assign(count, 255);
  } else if (o.segmentation != Segmentation::kNone) {
    SegmentOptions so;
    so.rule = o.segmentation == Segmentation::kRule1 ? AggregationRule::kFirstLevel : AggregationRule::kCoarsest;
    so.sizes = o.patchSizes;
    auto partition = segmentSurface(h, positions, o.filter, so);
    if (!partition.ok()) return partition.status();
    facePatch = partition->patchOfBaseFace;
    clusterOfPatch = partition->clusterOfPatch;
  }
  // 3. Wavelets, per patch filter, and one embedded stream per patch and per seam.
  const QuantizerParams params{o.relativeStep * diagonal, o.normalShift};
  constexpr size_t kHeader = ZerotreeDecoder::kHeaderSize;
  auto codeStream = [&](const PatchLayout& layout, uint32_t s, const std::vector<Vec3>& d, CodedStream* out) -> Status {
    if (!out->tree) {
      auto tree = layout.tree(h, s);
      if (!tree.ok()) return tree.status();
      out->tree = std::make_shared<const CoefficientTree>(std::move(tree).value());
    }
    auto q = quantizeTree(*out->tree, d, params);
    if (!q.ok()) return q.status();
    auto coded = encodeZerotree(*out->tree, *q);
    if (!coded.ok()) return coded.status();
    out->stream = std::move(coded).value();
    std::vector<uint8_t>& bytes = out->stream.bytes;
    std::copy(bytes.begin(), bytes.begin() + kHeader, out->header.begin());
    bytes.erase(bytes.begin(), bytes.begin() + kHeader);
    for (TruncationPoint& p : out->stream.points) p.bytes = p.bytes > kHeader ? p.bytes - kHeader : 0;
    out->params = params;
    return Status::Ok();
  };
  struct Coding {
    std::unique_ptr<PatchLayout> layout;
    std::vector<WaveletFilter> filters;
    std::vector<Vec3> details;
    std::vector<CodedStream> streams;
    // Full streams plus about what a stream's index record and fields take (horse, rule 1:
    // 760 B of index for 30 streams), to compare partitions.
    uint64_t cost() const {
      uint64_t bytes = 20 * streams.size();
      for (const CodedStream& c : streams) bytes += c.stream.bytes.size();
      return bytes;
    }
  };
  auto codeAll = [&](const std::vector<uint32_t>& partition, uint32_t patches,
                     std::vector<WaveletFilter> patchFilters) -> StatusOr<Coding> {
    auto layoutBuilt = PatchLayout::build(h, partition, patches);
    if (!layoutBuilt.ok()) return layoutBuilt.status();
    Coding c;
    c.layout = std::make_unique<PatchLayout>(std::move(layoutBuilt).value());
    c.filters = std::move(patchFilters);
    c.details = analyzePatches(h, *c.layout, positions, c.filters);
    c.streams.resize(c.layout->streamCount());
    for (uint32_t s = 0; s < c.streams.size(); ++s)
      PW_RETURN_IF_ERROR(codeStream(*c.layout, s, c.details, &c.streams[s]));
    return c;
  };
  auto first = codeAll(facePatch, uint32_t(clusterOfPatch.size()), std::vector<WaveletFilter>(clusterOfPatch.size(), o.filter));
  if (!first.ok()) return first.status();
  Coding coding = std::move(first).value();
  if (o.adaptive) {
    // A patch's filter touches only its own details (its stencils see its own vertices,
    // its seams' and the base), so each patch picks independently.
    const PatchLayout& layout = *coding.layout;
    const uint32_t P = layout.patchCount();
    std::vector<WaveletFilter>& filters = coding.filters;
    const WaveletFilter other = o.filter == WaveletFilter::kButterfly ? WaveletFilter::kLinear : WaveletFilter::kButterfly;
    const std::vector<Vec3> alternative = analyzePatches(h, layout, positions, std::vector<WaveletFilter>(P, other));
    for (uint32_t p = 0; p < P; ++p) {
      CodedStream trial;
      trial.tree = coding.streams[p].tree;
      PW_RETURN_IF_ERROR(codeStream(layout, p, alternative, &trial));
      if (trial.stream.bytes.size() < coding.streams[p].stream.bytes.size()) {
        coding.streams[p] = std::move(trial);
        filters[p] = other;
      }
    }
    for (uint32_t k = 0; k < coding.details.size(); ++k) {
      const uint32_t owner = layout.owner(k);  // a stream: patches first, then seams
      if (owner < P && filters[owner] == other) coding.details[k] = alternative[k];
    }
    // Neighbours that chose the same treatment gain nothing from their border: it costs
    // index bytes, a seam stream and one-sided predictions. They merge, and the merged
    // partition is coded again (with one treatment everywhere, the global chain).
    const AdaptiveMerge merge = mergeAlike(layout, filters, clusterOfPatch);
    if (merge.filters.size() < P) {
      rep.notes.push_back("adaptive: " + std::to_string(P) + " patches merged into " +
                          std::to_string(merge.filters.size()) + " of distinct filters");
      for (uint32_t& f : facePatch) f = merge.patchOf[f];
      clusterOfPatch = merge.clusters;
      auto merged = codeAll(facePatch, uint32_t(clusterOfPatch.size()), merge.filters);
      if (!merged.ok()) return merged.status();
      coding = std::move(merged).value();
    }
    // Patches of different filters must also beat one patch of either filter: of the
    // three, the fewest bytes for the same step (each single is tried, the cheaper wins).
    const uint32_t mixed = coding.layout->patchCount();
    if (mixed > 1) {
      const std::vector<uint32_t> one(facePatch.size(), 0);
      for (const WaveletFilter f : {WaveletFilter::kButterfly, WaveletFilter::kLinear}) {
        auto single = codeAll(one, 1, {f});
        if (!single.ok()) return single.status();
        if (single->cost() >= coding.cost()) continue;
        rep.notes.push_back("adaptive: one patch of the " +
                            std::string(f == WaveletFilter::kButterfly ? "Butterfly" : "linear") +
                            " filter codes in fewer bytes than " + std::to_string(mixed) + " patches of both" +
                            (coding.layout->patchCount() == 1 ? " and one of the other filter" : ""));
        facePatch = one;
        clusterOfPatch = {255};
        coding = std::move(single).value();
      }
    }
  }
  const std::vector<WaveletFilter>& filters = coding.filters;
  const std::vector<Vec3>& details = coding.details;
  std::vector<CodedStream>& streams = coding.streams;
  const PatchLayout& layout = *coding.layout;
  const uint32_t P = layout.patchCount(), S = layout.seamCount();
  rep.patches = P;
  rep.seams = S;
  rep.normalShare = detailStatistics(h, details).overall.normalShare();
  for (const CodedStream& c : streams) rep.fullStreamBytes += c.stream.bytes.size();

  auto totalError = [&](const std::vector<uint64_t>& grant) {
    double e = 0;
    for (size_t s = 0; s < streams.size(); ++s) e += errorAt(streams[s].stream.points, grant[s]);
    return e;
  };
  BundleIndex index;
  index.patches.resize(P);
  index.seams.resize(S);
  // The table of stream s as the index stores it: the doubling points of a stream cut at
  // `cut` (the index stores their errors only, range-coded), errors through `rms`
  // rounded as stored. The final tables are these at the cuts, the rate control's these
  // of the whole streams; the first are prefixes of the second (but for the cut), so
  // encoder and readers follow one order.
  static_assert(ZerotreeDecoder::kHeaderSize == sizeof(StreamRecord::streamHeader), "the index holds stream headers");
  auto tableOf = [&](uint32_t s, uint64_t cut, const std::function<double(double)>& rms) {
    const auto& points = streams[s].stream.points;
    std::vector<TruncationRecord> t;
    for (const uint32_t bytes : doublingTruncationBytes(cut)) {
      const float stored = storedRmsError(rms(errorAt(points, bytes)));
      t.push_back({bytes, t.empty() ? stored : std::min(stored, t.back().rmsError)});
    }
    return t;
  };
  auto orderOf = [&](const std::function<double(double)>& rms) {
    std::vector<std::vector<std::pair<double, double>>> tables(streams.size());
    for (uint32_t s = 0; s < streams.size(); ++s)
      for (const TruncationRecord& t : tableOf(s, streams[s].stream.bytes.size(), rms))
        tables[s].push_back({double(t.bytes), double(t.rmsError) * double(t.rmsError)});
    return fetchOrderOf(tables);
  };
  // Before calibration: the estimate alone.
  index.fetchOrder = orderOf([](double error) { return std::sqrt(error); });
  std::function<std::vector<uint64_t>(uint64_t)> grantsOf = [&](uint64_t budget) { return fetchGrants(index, budget); };

  // 4. Calibrate the error estimate against the surface distance to the coded mesh, at
  //    a few points of the fetch order.
  TriMesh codedMesh;
  codedMesh.positions = positions;
  codedMesh.triangles = h.faces(h.levels());
  const std::vector<Vec3> basePositions(positions.begin(), positions.begin() + sr.baseVertexCount);
  MetricOptions quick;
  quick.samples = 2 * codedMesh.triangles.size();
  quick.threads = o.threads;
  Calibration calibration;
  const uint64_t fullBytes = rep.fullStreamBytes;
  for (int i = 1; i <= int(kCalibrationPoints); ++i) {
    const uint64_t budget = uint64_t(std::exp(std::log(64.0) + (std::log(double(std::max<uint64_t>(fullBytes, 65))) -
                                                                 std::log(64.0)) * i / double(kCalibrationPoints)));
    const std::vector<uint64_t> grant = grantsOf(budget);
    const double error = totalError(grant);
    if (error <= 0) continue;
    auto decoded = decodeGrants(h, layout, basePositions, streams, grant, filters);
    if (!decoded.ok()) return decoded.status();
    auto d = surfaceDistance(codedMesh, *decoded, quick);
    if (!d.ok()) return d.status();
    calibration.bytes.push_back(double(budget));
    calibration.ratio.push_back(std::max(d->rms * d->rms, 1e-300) / error);
  }
  const TriMesh& reference = o.reference ? *o.reference : codedMesh;
  const double referenceDiagonal = boundingBox(reference.positions).diagonal();
  // RMS of a stream's share of the error (sqrt of its part of the squared distance).
  auto rmsOf = [&](double atBudget, double error) { return calibration.rms(atBudget, error); };
  auto rmsAt = [&](uint64_t budget) {
    return std::function<double(double)>([&rmsOf, budget](double error) { return rmsOf(double(budget), error); });
  };
  // From here on, the order at a budget is the one a reader derives from the tables
  // calibrated at that budget.
  grantsOf = [&](uint64_t budget) {
    index.fetchOrder = orderOf(rmsAt(budget));
    return fetchGrants(index, budget);
  };

  // 5. Rate control: how much of each stream goes in.
  const size_t baseChunkSize = 8 + encodedBase->bytes.size();
  index.inputVertices = o.inputVertices ? o.inputVertices : uint32_t(sr.positions.size());
  index.inputFaces = o.inputFaces ? o.inputFaces : uint32_t(codedMesh.triangles.size());
  index.baseVertices = sr.baseVertexCount;
  index.baseFaces = uint32_t(sr.baseFaces.size());
  index.levels = uint8_t(sr.levels);
  index.boxMin = {box.min.x(), box.min.y(), box.min.z()};
  index.boxMax = {box.max.x(), box.max.y(), box.max.z()};
  index.remeshRms = o.remeshRms;
  index.remeshHausdorff = o.remeshHausdorff;
  index.hasRemesh = o.hasRemesh;
  index.remesh = o.remesh;
  index.patchOfBaseFace = facePatch;
  index.chunks.resize(1 + streams.size());
  for (uint32_t s = 0; s < streams.size(); ++s) {
    StreamRecord& r = index.stream(s);
    index.chunks[1 + s].kind = s < P ? ChunkKind::kPatchStream : ChunkKind::kSeamStream;
    r.chunk = 1 + s;
    r.cluster = s < P ? clusterOfPatch[s] : 255;
    r.filter = uint8_t(s < P ? filters[s] : WaveletFilter::kButterfly);
    r.normalShift = uint8_t(o.normalShift);
    r.step = params.step;
    if (s >= P) r.patches = layout.seam(s - P).patch;
  }
  // Boxes and cones: patches from their finest faces, seam cones from the faces along them.
  {
    const int L = h.levels();
    std::vector<std::vector<uint32_t>> facesOf(streams.size());
    std::vector<uint32_t> seamOfBaseEdge(h.edgeCount(0), kNone);
    for (uint32_t s = 0; s < S; ++s)
      for (const uint32_t e : layout.seam(s).baseEdges) seamOfBaseEdge[e] = s;
    for (uint32_t f = 0; f < h.faceCount(L); ++f) facesOf[facePatch[Hierarchy::baseAncestor(L, f)]].push_back(f);
    for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
      if (seamOfBaseEdge[e] == kNone) continue;
      for (const uint32_t f0 : h.edge(0, e).face)
        for (uint32_t f = f0 << (2 * L); f < (f0 + 1) << (2 * L); ++f) facesOf[P + seamOfBaseEdge[e]].push_back(f);
    }
    for (uint32_t s = 0; s < streams.size(); ++s) {
      StreamRecord& r = index.stream(s);
      describeFaces(positions, codedMesh.triangles, facesOf[s], &r);
      // A seam's box: its two patches' together, which the index need not store.
      if (s >= P) setUnionBox(index.patches[r.patches[0]], index.patches[r.patches[1]], &r);
      // Stream boxes are stored relative to the mesh box: it must hold them (the coded
      // base, Draco-quantised, may lie a little outside the input's box).
      for (int a = 0; a < 3; ++a) {
        index.boxMin[a] = std::min(index.boxMin[a], double(r.boxMin[a]));
        index.boxMax[a] = std::max(index.boxMax[a], double(r.boxMax[a]));
      }
    }
  }
  // Header, index and base bytes with streams cut at `cut` (tables and fetch order as
  // stored; the index shrinks with the cuts, its tables keep the points before them).
  auto setTables = [&](const std::vector<uint64_t>& cut, uint64_t budget) {
    for (uint32_t s = 0; s < streams.size(); ++s) {
      StreamRecord& r = index.stream(s);
      r.truncation = tableOf(s, cut[s], rmsAt(budget));
      r.streamHeader = streams[s].header;
      r.flags = cut[s] == streams[s].stream.bytes.size() ? kPatchStreamComplete : 0;
      index.chunks[1 + s].length = cut[s];
    }
  };
  auto fixedBytesAt = [&](const std::vector<uint64_t>& cut, uint64_t budget) {
    const std::vector<FetchStep> order = index.fetchOrder;
    setTables(cut, budget);
    index.fetchOrder.clear();  // not stored: derived by readers
    const size_t bytes = writeBundleHeaderAndIndex(index).size() + baseChunkSize;
    index.fetchOrder = order;
    return bytes;
  };
  std::vector<uint64_t> full(streams.size());
  for (size_t s = 0; s < streams.size(); ++s) full[s] = streams[s].stream.bytes.size();
  // The largest the index gets (every stream whole): what a byte budget must hold first.
  const size_t fixedBytes = fixedBytesAt(full, fullBytes);

  std::vector<uint64_t> cut = full;
  uint64_t rateBudget = fullBytes;  // the budget whose calibration the tables use
  uint64_t targetBytes = o.targetBytes;
  if (o.targetBpv > 0) targetBytes = uint64_t(std::floor(o.targetBpv * index.inputVertices / 8.0));
  if (targetBytes > 0) {
    if (targetBytes < fixedBytes)
      return InvalidArgument("a budget of " + std::to_string(targetBytes) + " bytes does not hold the " +
                             std::to_string(fixedBytes) + "-byte header, index and base mesh");
    rateBudget = targetBytes - fixedBytes;
    cut = grantsOf(rateBudget);
    // Cut streams keep fewer points: spend what the smaller index leaves, while it fits.
    for (int round = 0; round < 3; ++round) {
      const uint64_t used = fixedBytesAt(cut, rateBudget);
      if (used >= targetBytes || targetBytes - used <= rateBudget) break;
      const uint64_t more = targetBytes - used;
      const std::vector<uint64_t> wider = grantsOf(more);
      uint64_t total = fixedBytesAt(wider, more);
      for (const uint64_t c : wider) total += c;
      if (total > targetBytes) break;
      rateBudget = more;
      cut = wider;
    }
  } else if (o.targetPsnr > 0) {
    // The first budget whose estimate meets the target, then checked by measurement and
    // moved on while it falls short.
    auto estimatedPsnr = [&](uint64_t budget) {
      const double coding = rmsOf(double(budget), totalError(grantsOf(budget)));
      return psnrOf(referenceDiagonal, std::sqrt(coding * coding + o.remeshRms * o.remeshRms));
    };
    uint64_t budget = 64;
    while (budget < fullBytes && estimatedPsnr(budget) < o.targetPsnr) budget += budget / 16 + 1;
    budget = std::min(budget, fullBytes);
    for (int attempt = 0;; ++attempt) {
      auto decoded = decodeGrants(h, layout, basePositions, streams, grantsOf(budget), filters);
      if (!decoded.ok()) return decoded.status();
      MetricOptions full;
      full.threads = o.threads;
      auto d = surfaceDistance(reference, *decoded, full);
      if (!d.ok()) return d.status();
      rep.measuredPsnr = d->psnr;
      if (d->psnr >= o.targetPsnr || budget >= fullBytes || attempt == 8) break;
      budget = std::min(fullBytes, budget + budget / 8 + 1);
    }
    if (rep.measuredPsnr < o.targetPsnr)
      rep.notes.push_back("PSNR target " + std::to_string(o.targetPsnr) + " dB not reached: " +
                          std::to_string(rep.measuredPsnr) + " dB");
    rateBudget = budget;
    cut = grantsOf(budget);
  }
  uint64_t kept = 0;
  for (uint64_t c : cut) kept += c;

  // 6. Truncation tables: the rate control's points of each kept prefix, ending at the cut.
  setTables(cut, rateBudget);
  // The index stores no steps: readers derive the order from these tables.
  index.fetchOrder.clear();
  {
    const double coding = rmsOf(double(kept), totalError(cut));
    rep.estimatedPsnr = psnrOf(referenceDiagonal, std::sqrt(coding * coding + o.remeshRms * o.remeshRms));
  }

  // 7. Assemble: header + index, base chunk, streams in index order.
  ByteWriter baseChunk;
  baseChunk.put(uint8_t(0));  // Draco
  baseChunk.putZeros(3);
  baseChunk.put(uint32_t(encodedBase->bytes.size()));
  baseChunk.putBytes(encodedBase->bytes.data(), encodedBase->bytes.size());
  const size_t headerBytes = writeBundleHeaderAndIndex(index).size();
  index.chunks[0] = {ChunkKind::kBase, crc32(baseChunk.bytes().data(), baseChunk.size()), headerBytes,
                     baseChunk.size()};
  uint64_t at = headerBytes + baseChunk.size();
  for (uint32_t s = 0; s < streams.size(); ++s) {
    index.chunks[1 + s] = {s < P ? ChunkKind::kPatchStream : ChunkKind::kSeamStream,
                           crc32(streams[s].stream.bytes.data(), size_t(cut[s])), at, cut[s]};
    at += cut[s];
  }
  index.fileSize = at;
  std::vector<uint8_t> file = writeBundleHeaderAndIndex(index);
  file.insert(file.end(), baseChunk.bytes().begin(), baseChunk.bytes().end());
  for (uint32_t s = 0; s < streams.size(); ++s)
    file.insert(file.end(), streams[s].stream.bytes.begin(), streams[s].stream.bytes.begin() + cut[s]);
  // What the writer rounded (boxes, cones, errors) must still make an index its reader takes.
  if (auto check = readBundleIndex(file.data(), file.size()); !check.ok())
    return FormatError("encoder wrote an index it cannot read: " + check.status().message());

  rep.bundleBytes = file.size();
  rep.headerBytes = headerBytes;
  rep.baseBytes = baseChunk.size();
  rep.streamBytes = kept;
  rep.bitsPerInputVertex = 8.0 * double(file.size()) / double(index.inputVertices);
  return file;
}

StatusOr<TriMesh> decodeBaseChunk(const uint8_t* chunk, size_t size) {
  auto draco = baseChunkDraco(chunk, size);
  if (!draco.ok()) return draco.status();
  return decodeBaseMesh(draco->data, draco->size);
}

StatusOr<TriMesh> decodeBundleFile(const std::vector<uint8_t>& file, uint64_t maxBytes, int depth,
                                   DecodeReport* report) {
  const size_t size = size_t(std::min<uint64_t>(file.size(), maxBytes));
  auto needed = bundleHeaderAndIndexSize(file.data(), size);
  if (!needed.ok()) return needed.status();
  if (*needed > size)
    return FormatError(std::to_string(size) + " bytes do not hold the header and index (" +
                       std::to_string(*needed) + " bytes)");
  auto decoder = BundleDecoder::open(file.data(), size);
  if (!decoder.ok()) return decoder.status();
  const BundleIndex& index = decoder->index();
  // A short file is a prefix (an interrupted download); bytes past the end are ignored.
  if (report && index.fileSize != file.size() && maxBytes >= file.size())
    report->notes.push_back("file of " + std::to_string(file.size()) + " bytes, the bundle has " +
                            std::to_string(index.fileSize) + (file.size() < index.fileSize ? ": decoded as a prefix"
                                                                                          : ": the rest ignored"));
  const ChunkRecord& baseChunk = index.chunks[0];
  if (baseChunk.offset + baseChunk.length > size)
    return FormatError(std::to_string(size) + " bytes do not hold the base mesh (it ends at byte " +
                       std::to_string(baseChunk.offset + baseChunk.length) + ")");
  const uint8_t* baseBytes = file.data() + baseChunk.offset;
  if (crc32(baseBytes, size_t(baseChunk.length)) != baseChunk.crc32) return FormatError("base chunk: CRC mismatch");
  auto base = decodeBaseChunk(baseBytes, size_t(baseChunk.length));
  if (!base.ok()) return base.status();
  PW_RETURN_IF_ERROR(decoder->setBaseMesh(*base));
  uint64_t used = baseChunk.offset + baseChunk.length;
  for (uint32_t p = 0; p < index.streamCount(); ++p) {
    const ChunkRecord& chunk = index.chunks[index.stream(p).chunk];
    if (chunk.offset >= size) continue;
    const uint64_t available = std::min<uint64_t>(chunk.length, size - chunk.offset);
    Status status = decoder->feedStream(p, file.data() + chunk.offset, size_t(available));
    if (status.ok() && available == chunk.length) status = decoder->finishStream(p);
    used = std::max(used, chunk.offset + available);
    if (status.ok()) continue;
    // Only this stream is lost: synthesise the others as if it had not arrived.
    PW_RETURN_IF_ERROR(decoder->dropStream(p));
    if (report) {
      report->damagedPatches.push_back(p);
      report->notes.push_back(std::string(p < index.patches.size() ? "patch " : "seam ") +
                              std::to_string(p < index.patches.size() ? p : p - index.patches.size()) + " (chunk " +
                              std::to_string(index.stream(p).chunk) + ") dropped: " + status.message());
    }
  }
  if (report) report->bytesUsed = used;
  return decoder->mesh(depth);
}

StatusOr<PatchMesh> decodeBundleSelective(const std::vector<uint8_t>& file, const SelectiveDecode& request,
                                          DecodeReport* report) {
  auto needed = bundleHeaderAndIndexSize(file.data(), file.size());
  if (!needed.ok()) return needed.status();
  if (*needed > file.size()) return FormatError("the file does not hold the header and index");
  auto decoder = BundleDecoder::open(file.data(), file.size());
  if (!decoder.ok()) return decoder.status();
  const BundleIndex& index = decoder->index();
  const ChunkRecord& baseChunk = index.chunks[0];
  if (baseChunk.offset + baseChunk.length > file.size()) return FormatError("the file does not hold the base mesh");
  const uint8_t* baseBytes = file.data() + baseChunk.offset;
  if (crc32(baseBytes, size_t(baseChunk.length)) != baseChunk.crc32) return FormatError("base chunk: CRC mismatch");
  auto base = decodeBaseChunk(baseBytes, size_t(baseChunk.length));
  if (!base.ok()) return base.status();
  PW_RETURN_IF_ERROR(decoder->setBaseMesh(*base));
  const uint32_t P = uint32_t(index.patches.size());
  const uint64_t fixed = fixedBundleBytes(index);
  if (request.bytes < fixed)
    return InvalidArgument(std::to_string(request.bytes) + " bytes do not hold the " + std::to_string(fixed) +
                           "-byte header, index and base mesh");
  const uint64_t budget = request.bytes == UINT64_MAX ? UINT64_MAX : request.bytes - fixed;

  std::vector<uint64_t> grant(index.streamCount(), 0);
  MeshRequest mesh;
  mesh.depth = request.depth;
  if (request.roi.empty()) {
    grant = fetchGrants(index, budget);
  } else {
    std::vector<uint8_t> inRoi(P, 0), roiStream(index.streamCount(), 0), otherStream(index.streamCount(), 0);
    for (const uint32_t p : request.roi) {
      if (p >= P) return InvalidArgument("no patch " + std::to_string(p) + " (the bundle has " + std::to_string(P) + ")");
      inRoi[p] = 1;
    }
    for (uint32_t p = 0; p < P; ++p)
      if (inRoi[p])
        for (const uint32_t s : decoder->streamsOfPatch(p)) roiStream[s] = 1;
    for (uint32_t s = 0; s < index.streamCount(); ++s) otherStream[s] = !roiStream[s];
    grant = fetchGrants(index, budget, &roiStream);
    mesh.patchDepth.assign(P, request.depth);
    for (uint32_t p = 0; p < P; ++p) {
      if (inRoi[p]) continue;
      mesh.patchDepth[p] = request.others == OthersMode::kBase ? 0 : -1;
    }
    if (request.others == OthersMode::kBytes) {
      const std::vector<uint64_t> more = fetchGrants(index, request.othersBytes, &otherStream);
      for (uint32_t s = 0; s < grant.size(); ++s) grant[s] += more[s];
    }
  }
  uint64_t used = fixed;
  for (uint32_t s = 0; s < index.streamCount(); ++s) {
    if (grant[s] == 0) continue;
    const ChunkRecord& chunk = index.chunks[index.stream(s).chunk];
    Status status = decoder->feedStream(s, file.data() + chunk.offset, size_t(grant[s]));
    if (status.ok() && grant[s] == chunk.length) status = decoder->finishStream(s);
    used += grant[s];
    if (status.ok()) continue;
    PW_RETURN_IF_ERROR(decoder->dropStream(s));
    if (report) {
      report->damagedPatches.push_back(s);
      report->notes.push_back("stream " + std::to_string(s) + " dropped: " + status.message());
    }
  }
  if (report) report->bytesUsed = used;
  return decoder->mesh(mesh);
}

}  // namespace patchwave
