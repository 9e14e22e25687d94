// Stage 7: the index (what the streams and the base make it, then the tables at the
// cuts) and the file: header and index, base chunk, streams in index order, exact tail.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/byte_io.h"
#include "core/constants.h"
#include "core/crc32.h"
#include "encode/stages.h"
#include "wavelet/transform.h"

namespace patchwave::encode {
namespace {

// The base chunk: its wrapper (FORMAT.md) around the Draco bitstream.
std::vector<uint8_t> baseChunkOf(const std::vector<uint8_t>& draco) {
  ByteWriter w;
  w.put(kBaseEncodingDraco);
  w.putZeros(3);
  w.put(uint32_t(draco.size()));
  w.putBytes(draco.data(), draco.size());
  return std::move(w.bytes());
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
    r->coneCos = angle >= kPi ? -1.0f : float(std::max(-1.0, std::cos(angle) - 1e-7));
  }
}

// The finest faces of every stream: a patch's own, a seam's those of the base faces
// along it.
std::vector<std::vector<uint32_t>> streamFaces(const Hierarchy& h, const PatchLayout& layout,
                                               const std::vector<uint32_t>& patchOfBaseFace) {
  const int L = h.levels();
  const uint32_t P = layout.patchCount();
  std::vector<std::vector<uint32_t>> facesOf(layout.streamCount());
  std::vector<uint32_t> seamOfBaseEdge(h.edgeCount(0), kNone);
  for (uint32_t s = 0; s < layout.seamCount(); ++s)
    for (const uint32_t e : layout.seam(s).baseEdges) seamOfBaseEdge[e] = s;
  for (uint32_t f = 0; f < h.faceCount(L); ++f) facesOf[patchOfBaseFace[Hierarchy::baseAncestor(L, f)]].push_back(f);
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    if (seamOfBaseEdge[e] == kNone) continue;
    for (const uint32_t f0 : h.edge(0, e).face)
      for (uint32_t f = f0 << (2 * L); f < (f0 + 1) << (2 * L); ++f) facesOf[P + seamOfBaseEdge[e]].push_back(f);
  }
  return facesOf;
}

}  // namespace

BundleDraft::BundleDraft(const SemiRegularMesh& sr, const EncodeOptions& o, const EncodeSource& source,
                         const CodedBase& base, const PatchPartition& partition, const StreamCoding& coding,
                         const ExactRecord& exact, const std::vector<uint8_t>* tail)
    : coding_(&coding), tail_(tail), baseChunk_(baseChunkOf(base.draco)) {
  const Hierarchy& h = base.hierarchy;
  const PatchLayout& layout = *coding.layout;
  const uint32_t P = layout.patchCount(), streams = layout.streamCount();
  const Box3 box = boundingBox(sr.positions);
  BundleIndex& index = index_;
  index.patches.resize(P);
  index.seams.resize(layout.seamCount());
  index.inputVertices = source.inputVertices ? source.inputVertices : uint32_t(sr.positions.size());
  index.inputFaces = source.inputFaces ? source.inputFaces : h.faceCount(h.levels());
  index.baseVertices = sr.baseVertexCount;
  index.baseFaces = uint32_t(sr.baseFaces.size());
  index.levels = uint8_t(sr.levels);
  index.boxMin = {box.min.x(), box.min.y(), box.min.z()};
  index.boxMax = {box.max.x(), box.max.y(), box.max.z()};
  index.remeshRms = source.remeshRms;
  index.remeshHausdorff = source.remeshHausdorff;
  index.hasRemesh = source.hasRemesh;
  index.remesh = source.remesh;
  index.patchOfBaseFace = partition.patchOfBaseFace;
  index.creaseEdges = base.creaseEdges;
  index.exact = exact;
  index.chunks.resize(1 + streams);
  // The tail's length now: the index's size depends on it.
  if (tail) index.chunks.push_back({ChunkKind::kExactMesh, 0, 0, tail->size()});
  for (uint32_t s = 0; s < streams; ++s) {
    StreamRecord& r = index.stream(s);
    index.chunks[1 + s].kind = s < P ? ChunkKind::kPatchStream : ChunkKind::kSeamStream;
    r.chunk = 1 + s;
    r.cluster = s < P ? partition.clusterOfPatch[s] : 255;
    r.filter = uint8_t(s < P ? coding.filters[s] : WaveletFilter::kButterfly);
    r.normalShift = uint8_t(o.normalShift);
    r.step = coding.streams[s].params.step;
    if (s >= P) r.patches = layout.seam(s - P).patch;
  }
  // Boxes and cones: patches from their finest faces, seam cones from the faces along them.
  const std::vector<std::vector<uint32_t>> facesOf = streamFaces(h, layout, partition.patchOfBaseFace);
  for (uint32_t s = 0; s < streams; ++s) {
    StreamRecord& r = index.stream(s);
    describeFaces(base.positions, h.faces(h.levels()), facesOf[s], &r);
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

void BundleDraft::setTables(const std::vector<uint64_t>& cut, uint64_t budget, const RateModel& model) {
  for (uint32_t s = 0; s < cut.size(); ++s) {
    StreamRecord& r = index_.stream(s);
    const CodedStream& stream = coding_->streams[s];
    r.truncation = model.table(s, cut[s], budget);
    r.streamHeader = stream.header;
    r.flags = cut[s] == stream.stream.bytes.size() ? kStreamComplete : 0;
    index_.chunks[1 + s].length = cut[s];
  }
}

size_t BundleDraft::fixedBytes(const std::vector<uint64_t>& cut, uint64_t budget, const RateModel& model) {
  setTables(cut, budget, model);
  return writeBundleHeaderAndIndex(index_).size() + baseChunk_.size();
}

StatusOr<std::vector<uint8_t>> BundleDraft::assemble(const RateCut& rate, const RateModel& model,
                                                     EncodeReport* report) {
  const std::vector<uint64_t>& cut = rate.cut;
  // The index stores no fetch order: readers derive it from these tables.
  setTables(cut, rate.budget, model);
  const size_t headerBytes = writeBundleHeaderAndIndex(index_).size();
  index_.chunks[0] = {ChunkKind::kBase, crc32(baseChunk_.data(), baseChunk_.size()), headerBytes, baseChunk_.size()};
  uint64_t at = headerBytes + baseChunk_.size(), kept = 0;
  for (uint32_t s = 0; s < cut.size(); ++s) {
    index_.chunks[1 + s] = {s < index_.patches.size() ? ChunkKind::kPatchStream : ChunkKind::kSeamStream,
                            crc32(coding_->streams[s].stream.bytes.data(), size_t(cut[s])), at, cut[s]};
    at += cut[s];
    kept += cut[s];
  }
  if (tail_) {
    index_.chunks.back() = {ChunkKind::kExactMesh, crc32(tail_->data(), tail_->size()), at, tail_->size()};
    at += tail_->size();
  }
  index_.fileSize = at;
  std::vector<uint8_t> file = writeBundleHeaderAndIndex(index_);
  file.insert(file.end(), baseChunk_.begin(), baseChunk_.end());
  for (uint32_t s = 0; s < cut.size(); ++s) {
    const std::vector<uint8_t>& bytes = coding_->streams[s].stream.bytes;
    file.insert(file.end(), bytes.begin(), bytes.begin() + cut[s]);
  }
  if (tail_) file.insert(file.end(), tail_->begin(), tail_->end());
  // What the writer rounded (boxes, cones, errors) must still make an index its reader takes.
  if (auto check = readBundleIndex(file.data(), file.size()); !check.ok())
    return FormatError("encoder wrote an index it cannot read: " + check.status().message());
  report->bundleBytes = file.size();
  report->headerBytes = headerBytes;
  report->baseBytes = baseChunk_.size();
  report->streamBytes = kept;
  report->bitsPerInputVertex = 8.0 * double(file.size()) / double(index_.inputVertices);
  return file;
}

}  // namespace patchwave::encode
