#include <string>

#include "core/byte_io.h"
#include "core/crc32.h"
#include "patchwave/decode.h"

namespace patchwave {

StatusOr<BytesView> baseChunkDraco(const uint8_t* chunk, size_t size) {
  ByteReader r(chunk, size);
  const uint8_t encoding = r.get<uint8_t>();
  r.skip(3);
  const uint32_t length = r.get<uint32_t>();
  if (r.failed()) return FormatError("base chunk: " + std::to_string(size) + " bytes, too short for its header");
  if (encoding != 0) return Unsupported("base chunk: unknown encoding " + std::to_string(encoding));
  const uint8_t* draco = r.take(length);
  if (!draco)
    return FormatError("base chunk: Draco length " + std::to_string(length) + " exceeds the " +
                       std::to_string(r.remaining()) + " bytes left");
  return BytesView{draco, length};
}

std::string tooManyDecodedFaces(uint64_t faces, int level) {
  return std::to_string(faces) + " faces at level " + std::to_string(level) + ", more than this decoder holds (" +
         std::to_string(kMaxDecodedFaces) + ")";
}

StatusOr<BundleDecoder> BundleDecoder::open(const uint8_t* data, size_t size) {
  auto index = readBundleIndex(data, size);
  if (!index.ok()) return index.status();
  const uint64_t finest = uint64_t(index->baseFaces) << (2 * index->levels);
  if (finest > kMaxDecodedFaces) return FormatError("bundle index: " + tooManyDecodedFaces(finest, index->levels));
  BundleDecoder d;
  d.index_ = std::move(index).value();
  d.patches_.resize(d.index_.patches.size());
  return d;
}

Status BundleDecoder::setBaseMesh(const TriMesh& base) {
  if (base.positions.size() != index_.baseVertices || base.triangles.size() != index_.baseFaces)
    return FormatError("base mesh has " + std::to_string(base.positions.size()) + " vertices and " +
                       std::to_string(base.triangles.size()) + " faces, the index says " +
                       std::to_string(index_.baseVertices) + " and " + std::to_string(index_.baseFaces));
  auto built = Hierarchy::build(index_.baseVertices, base.triangles, index_.levels);
  if (!built.ok()) return FormatError("base mesh: " + built.status().message());
  hierarchy_ = std::make_unique<Hierarchy>(std::move(built).value());
  basePositions_ = base.positions;
  const std::vector<uint32_t> roots = baseRoots(*hierarchy_);
  for (PatchState& p : patches_) {
    auto decoder = ZerotreeDecoder::create(*hierarchy_, roots);
    if (!decoder.ok()) return decoder.status();
    p = PatchState{};
    p.decoder = std::make_unique<ZerotreeDecoder>(std::move(decoder).value());
  }
  return Status::Ok();
}

Status BundleDecoder::checkPatch(uint32_t patch) const {
  if (patch >= patches_.size()) return InvalidArgument("no patch " + std::to_string(patch));
  if (!hierarchy_) return InvalidArgument("the base mesh must come before patch streams");
  return Status::Ok();
}

Status BundleDecoder::dropPatch(uint32_t patch) {
  PW_RETURN_IF_ERROR(checkPatch(patch));
  auto decoder = ZerotreeDecoder::create(*hierarchy_, baseRoots(*hierarchy_));
  if (!decoder.ok()) return decoder.status();
  patches_[patch] = PatchState{};
  patches_[patch].decoder = std::make_unique<ZerotreeDecoder>(std::move(decoder).value());
  return Status::Ok();
}

Status BundleDecoder::feedPatch(uint32_t patch, const uint8_t* data, size_t size) {
  PW_RETURN_IF_ERROR(checkPatch(patch));
  PatchState& p = patches_[patch];
  const uint64_t length = index_.chunks[index_.patches[patch].chunk].length;
  if (p.finished || size > length - p.received)
    return FormatError("patch " + std::to_string(patch) + ": more bytes than its stream's " +
                       std::to_string(length));
  p.received += size;
  p.crc = crc32(data, size, p.crc);
  return p.decoder->feed(data, size);
}

Status BundleDecoder::finishPatch(uint32_t patch) {
  PW_RETURN_IF_ERROR(checkPatch(patch));
  PatchState& p = patches_[patch];
  const ChunkRecord& chunk = index_.chunks[index_.patches[patch].chunk];
  if (p.received != chunk.length)
    return FormatError("patch " + std::to_string(patch) + ": " + std::to_string(p.received) + " of " +
                       std::to_string(chunk.length) + " bytes received");
  if (p.crc != chunk.crc32) return FormatError("patch " + std::to_string(patch) + ": CRC mismatch");
  p.finished = true;
  // A stream cut by rate control ends mid-code: its last bytes are all there is.
  if (!(index_.patches[patch].flags & kPatchStreamComplete)) return Status::Ok();
  return p.decoder->finish();
}

std::vector<Vec3> BundleDecoder::details() const {
  std::vector<Vec3> all(hierarchy_ ? coefficientCount(*hierarchy_) : 0, Vec3::Zero());
  std::vector<Vec3> part;
  for (size_t i = 0; i < patches_.size(); ++i) {
    if (!patches_[i].decoder) continue;
    const PatchRecord& record = index_.patches[i];
    patches_[i].decoder->view().dequantized(QuantizerParams{record.step, record.normalShift}, &part);
    // Patches own disjoint trees: outside its trees a patch's details are 0.
    for (size_t k = 0; k < all.size() && k < part.size(); ++k) all[k] += part[k];
  }
  return all;
}

StatusOr<TriMesh> BundleDecoder::mesh(int depth) const {
  if (!hierarchy_) return InvalidArgument("no base mesh yet");
  const int levels = hierarchy_->levels();
  if (depth < 0 || depth > levels) depth = levels;
  // One filter for the whole surface until patches carry their own.
  WaveletOptions options;
  options.filter = index_.patches.empty() ? WaveletFilter::kButterfly : WaveletFilter(index_.patches[0].filter);
  TriMesh out;
  out.positions = synthesize(*hierarchy_, basePositions_, details(), options, depth);
  out.triangles = hierarchy_->faces(depth);
  return out;
}

}  // namespace patchwave
