#include <algorithm>
#include <string>

#include "coding/coding.h"
#include "core/byte_io.h"
#include "core/crc32.h"
#include "core/message.h"
#include "hierarchy/hierarchy.h"
#include "patch/patches.h"
#include "patchwave/decode.h"

namespace patchwave {

struct BundleDecoder::Decoded {
  struct Stream {
    std::unique_ptr<const CoefficientTree> tree;  // kept when the stream is dropped
    std::unique_ptr<ZerotreeDecoder> decoder;     // made at the first byte; reads `tree`
    uint64_t received = 0;
    uint32_t crc = 0;
    bool finished = false;
  };
  std::vector<Vec3> basePositions;
  Hierarchy hierarchy;
  PatchLayout layout;  // refers to `hierarchy`: Decoded stays at one address
  std::vector<Stream> streams;
};

BundleDecoder::BundleDecoder() = default;
BundleDecoder::BundleDecoder(BundleDecoder&&) noexcept = default;
BundleDecoder& BundleDecoder::operator=(BundleDecoder&&) noexcept = default;
BundleDecoder::~BundleDecoder() = default;

bool BundleDecoder::hasBase() const { return decoded_ != nullptr; }
const Hierarchy& BundleDecoder::hierarchy() const { return decoded_->hierarchy; }
const PatchLayout& BundleDecoder::layout() const { return decoded_->layout; }
uint64_t BundleDecoder::bytesReceived(uint32_t stream) const {
  return decoded_ && stream < decoded_->streams.size() ? decoded_->streams[stream].received : 0;
}
bool BundleDecoder::finished(uint32_t stream) const {
  return decoded_ && stream < decoded_->streams.size() && decoded_->streams[stream].finished;
}

StatusOr<BytesView> baseChunkDraco(const uint8_t* chunk, size_t size) {
  ByteReader r(chunk, size);
  const uint8_t encoding = r.get<uint8_t>();
  r.skip(kBaseChunkHeaderSize - 5);  // reserved
  const uint32_t length = r.get<uint32_t>();
  if (r.failed()) return FormatError(str("base chunk: ", size, " bytes, too short for its header"));
  if (encoding != kBaseEncodingDraco) return Unsupported(str("base chunk: unknown encoding ", encoding));
  const uint8_t* draco = r.take(length);
  if (!draco)
    return FormatError(str("base chunk: Draco length ", length, " exceeds the ", r.remaining(), " bytes left"));
  return BytesView{draco, length};
}

StatusOr<BytesView> exactTailDraco(const BundleIndex& index, const uint8_t* chunk, size_t size) {
  const ChunkRecord* tail = index.exactTail();
  if (!tail) return InvalidArgument("the bundle has no exact tail");
  if (size != tail->length) return FormatError(str("exact tail: ", size, " bytes, the index says ", tail->length));
  if (crc32(chunk, size) != tail->crc32) return FormatError("exact tail: CRC mismatch");
  return BytesView{chunk, size};
}

std::string tooManyDecodedFaces(uint64_t faces, int level) {
  return str(faces, " faces at level ", level, ", more than this decoder holds (", kMaxDecodedFaces, ")");
}

StatusOr<BundleDecoder> BundleDecoder::open(const uint8_t* data, size_t size) {
  auto index = readBundleIndex(data, size);
  if (!index.ok()) return index.status();
  const uint64_t finest = uint64_t(index->baseFaces) << (2 * index->levels);
  if (finest > kMaxDecodedFaces) return FormatError("bundle index: " + tooManyDecodedFaces(finest, index->levels));
  BundleDecoder d;
  d.index_ = std::move(index).value();
  return d;
}

Status BundleDecoder::setBaseMesh(const TriMesh& base) {
  if (base.positions.size() != index_.baseVertices || base.triangles.size() != index_.baseFaces)
    return FormatError(str("base mesh has ", base.positions.size(), " vertices and ", base.triangles.size(),
                           " faces, the index says ", index_.baseVertices, " and ", index_.baseFaces));
  auto built = Hierarchy::build(index_.baseVertices, base.triangles, index_.levels, FinestLevel::kFacesOnly);
  if (!built.ok()) return FormatError("base mesh: " + built.status().message());
  if (!index_.creaseEdges.empty()) {
    std::vector<uint8_t> crease(built->edgeCount(0), 0);
    for (const uint32_t e : index_.creaseEdges) {
      if (e >= crease.size())
        return FormatError(str("bundle index: crease edge ", e, " of a base of ", crease.size(), " edges"));
      crease[e] = 1;
    }
    const Status marked = built->markCreases(crease);
    if (!marked.ok()) return FormatError("bundle index: " + marked.message());
  }
  auto layout = PatchLayout::build(*built, index_.patchOfBaseFace, uint32_t(index_.patches.size()));
  if (!layout.ok()) return FormatError("bundle index: " + layout.status().message());
  // The seams follow from the partition; the index must list the same ones.
  if (layout->seamCount() != index_.seams.size())
    return FormatError(str("bundle index: ", index_.seams.size(), " seams, the partition makes ", layout->seamCount()));
  for (uint32_t s = 0; s < layout->seamCount(); ++s)
    if (layout->seam(s).patch != index_.seams[s].patches)
      return FormatError(str("bundle index: seam ", s, " joins patches ", index_.seams[s].patches[0], " and ",
                             index_.seams[s].patches[1], ", the partition says ", layout->seam(s).patch[0], " and ",
                             layout->seam(s).patch[1]));
  decoded_.reset(new Decoded{base.positions, std::move(built).value(), std::move(layout).value(), {}});
  decoded_->streams = std::vector<Decoded::Stream>(index_.streamCount());
  return Status::Ok();
}

Status BundleDecoder::checkStream(uint32_t stream) const {
  if (stream >= index_.streamCount())
    return InvalidArgument(str("no stream ", stream, " (the bundle has ", index_.patches.size(), " patches and ",
                               index_.seams.size(), " seams)"));
  if (!decoded_) return InvalidArgument("the base mesh must come before patch and seam streams");
  return Status::Ok();
}

std::vector<uint32_t> BundleDecoder::streamsOfPatch(uint32_t patch) const {
  if (!decoded_ || patch >= index_.patches.size()) return {};
  return decoded_->layout.streamsOfPatch(patch);
}

Status BundleDecoder::dropStream(uint32_t stream) {
  PW_RETURN_IF_ERROR(checkStream(stream));
  Decoded::Stream& s = decoded_->streams[stream];
  s.decoder.reset();
  s.received = 0;
  s.crc = 0;
  s.finished = false;
  return Status::Ok();
}

Status BundleDecoder::feedStream(uint32_t stream, const uint8_t* data, size_t size) {
  PW_RETURN_IF_ERROR(checkStream(stream));
  Decoded::Stream& s = decoded_->streams[stream];
  const uint64_t length = index_.chunks[index_.stream(stream).chunk].length;
  if (s.finished || size > length - s.received)
    return FormatError(str(index_.streamName(stream), ": more bytes than its stream's ", length));
  if (size == 0) return s.decoder ? s.decoder->status() : Status::Ok();
  if (!s.decoder) {
    // State for this stream's coefficients only, made when its first byte arrives.
    if (!s.tree) {
      auto tree = decoded_->layout.tree(decoded_->hierarchy, stream);
      if (!tree.ok()) return tree.status();
      s.tree = std::make_unique<const CoefficientTree>(std::move(tree).value());
    }
    // The stream's header is in its index record; the chunk continues it.
    auto decoder = ZerotreeDecoder::create(*s.tree, index_.stream(stream).streamHeader);
    if (!decoder.ok()) return decoder.status();
    s.decoder = std::make_unique<ZerotreeDecoder>(std::move(decoder).value());
  }
  s.received += size;
  s.crc = crc32(data, size, s.crc);
  return s.decoder->feed(data, size);
}

Status BundleDecoder::finishStream(uint32_t stream) {
  PW_RETURN_IF_ERROR(checkStream(stream));
  Decoded::Stream& s = decoded_->streams[stream];
  const StreamRecord& record = index_.stream(stream);
  const ChunkRecord& chunk = index_.chunks[record.chunk];
  if (s.received != chunk.length)
    return FormatError(str(index_.streamName(stream), ": ", s.received, " of ", chunk.length, " bytes received"));
  if (s.crc != chunk.crc32) return FormatError(index_.streamName(stream) + ": CRC mismatch");
  s.finished = true;
  // A stream cut by rate control ends mid-code: its last bytes are all there is.
  if (!(record.flags & kStreamComplete) || !s.decoder) return Status::Ok();
  return s.decoder->finish();
}

std::vector<Vec3> BundleDecoder::details() const {
  if (!decoded_) return {};
  // Every coefficient belongs to one stream's tree, and scatter() writes each of its
  // tree's: zeros are needed only when some stream has no decoder yet (Vec3() is
  // uninitialised).
  bool allStreams = true;
  for (const Decoded::Stream& stream : decoded_->streams) allStreams &= stream.decoder != nullptr;
  std::vector<Vec3> all(coefficientCount(decoded_->hierarchy));
  if (!allStreams) std::fill(all.begin(), all.end(), Vec3::Zero());
  for (uint32_t i = 0; i < decoded_->streams.size(); ++i) {
    const Decoded::Stream& stream = decoded_->streams[i];
    if (!stream.decoder) continue;
    const StreamRecord& record = index_.stream(i);
    // Streams own disjoint trees: each writes its own coefficients only.
    stream.decoder->view().scatter(QuantizerParams{record.step, record.normalShift}, &all);
  }
  return all;
}

std::vector<WaveletFilter> BundleDecoder::filters() const {
  std::vector<WaveletFilter> out;
  for (const StreamRecord& p : index_.patches) out.push_back(WaveletFilter(p.filter));
  return out;
}

StatusOr<TriMesh> BundleDecoder::mesh(int depth) const {
  if (!decoded_) return InvalidArgument("no base mesh yet");
  const Hierarchy& h = decoded_->hierarchy;
  const int levels = h.levels();
  if (depth < 0 || depth > levels) depth = levels;
  TriMesh out;
  out.positions = synthesizePatches(h, decoded_->layout, decoded_->basePositions, details(), filters(), depth);
  out.triangles = h.faces(depth);
  return out;
}

StatusOr<PatchMesh> BundleDecoder::mesh(const MeshRequest& request) const {
  if (!decoded_) return InvalidArgument("no base mesh yet");
  const Hierarchy& h = decoded_->hierarchy;
  const int levels = h.levels();
  auto clampDepth = [levels](int d) { return d < 0 || d > levels ? levels : d; };
  std::vector<int> depth(index_.patches.size(), clampDepth(request.depth));
  for (size_t p = 0; p < depth.size() && p < request.patchDepth.size(); ++p)
    depth[p] = clampDepth(request.patchDepth[p]);
  const int deepest = depth.empty() ? 0 : *std::max_element(depth.begin(), depth.end());
  PatchMesh out;
  out.mesh.positions = synthesizePatches(h, decoded_->layout, decoded_->basePositions, details(), filters(), deepest);
  out.mesh.triangles = patchFaces(h, decoded_->layout, depth, &out.mesh.positions, &out.facePatch);
  return out;
}

}  // namespace patchwave
