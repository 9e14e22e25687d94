// Whole-file and selective decoding of a bundle held in memory: the flow a client with
// all (or the first) bytes of a file follows, in one place for the native tool and the
// WebAssembly module. Only the base chunk's Draco bytes are left to the caller.
#include <algorithm>
#include <string>

#include "core/crc32.h"
#include "core/message.h"
#include "patchwave/decode.h"

namespace patchwave {
namespace {

// Feeds stream s its first `bytes` bytes of `data`, finishing it when they are the whole
// chunk; a stream that fails is dropped (its details stay 0) and reported, the others
// decode as if it had not arrived.
Status feedOrDrop(BundleDecoder* decoder, uint32_t s, const uint8_t* data, uint64_t bytes, DecodeReport* report) {
  const BundleIndex& index = decoder->index();
  const ChunkRecord& chunk = index.chunks[index.stream(s).chunk];
  Status status = decoder->feedStream(s, data + chunk.offset, size_t(bytes));
  if (status.ok() && bytes == chunk.length) status = decoder->finishStream(s);
  if (status.ok()) return status;
  PW_RETURN_IF_ERROR(decoder->dropStream(s));
  if (report) {
    report->damagedStreams.push_back(s);
    report->notes.push_back(
        str(index.streamName(s), " (chunk ", index.stream(s).chunk, ") dropped: ", status.message()));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<OpenedFile> openBundleFile(const uint8_t* data, size_t size) {
  auto needed = bundleHeaderAndIndexSize(data, size);
  if (!needed.ok()) return needed.status();
  if (*needed > size) return FormatError(str(size, " bytes do not hold the header and index (", *needed, " bytes)"));
  auto decoder = BundleDecoder::open(data, size);
  if (!decoder.ok()) return decoder.status();
  const ChunkRecord& base = decoder->index().chunks[0];
  if (base.offset + base.length > size)
    return FormatError(str(size, " bytes do not hold the base mesh (it ends at byte ", base.offset + base.length, ")"));
  const uint8_t* baseBytes = data + base.offset;
  if (crc32(baseBytes, size_t(base.length)) != base.crc32) return FormatError("base chunk: CRC mismatch");
  auto draco = baseChunkDraco(baseBytes, size_t(base.length));
  if (!draco.ok()) return draco.status();
  return OpenedFile{std::move(decoder).value(), *draco};
}

Status feedBundleFile(BundleDecoder* decoder, const uint8_t* data, size_t size, DecodeReport* report) {
  const BundleIndex& index = decoder->index();
  uint64_t used = index.chunks[0].offset + index.chunks[0].length;
  for (uint32_t s = 0; s < index.streamCount(); ++s) {
    const ChunkRecord& chunk = index.chunks[index.stream(s).chunk];
    if (chunk.offset >= size) continue;
    const uint64_t available = std::min<uint64_t>(chunk.length, size - chunk.offset);
    PW_RETURN_IF_ERROR(feedOrDrop(decoder, s, data, available, report));
    used = std::max(used, chunk.offset + available);
  }
  if (report) report->bytesUsed = used;
  return Status::Ok();
}

StatusOr<MeshRequest> feedSelective(BundleDecoder* decoder, const uint8_t* data, const SelectiveDecode& request,
                                    DecodeReport* report) {
  const BundleIndex& index = decoder->index();
  const uint32_t P = uint32_t(index.patches.size());
  const uint64_t fixed = fixedBundleBytes(index);
  if (request.bytes < fixed)
    return InvalidArgument(str(request.bytes, " bytes do not hold the ", fixed, "-byte header, index and base mesh"));
  const uint64_t budget = request.bytes == UINT64_MAX ? UINT64_MAX : request.bytes - fixed;

  std::vector<uint64_t> grant;
  MeshRequest mesh;
  mesh.depth = request.depth;
  if (request.roi.empty()) {
    grant = fetchGrants(index, budget);
  } else {
    std::vector<uint8_t> inRoi(P, 0), roiStream(index.streamCount(), 0), otherStream(index.streamCount(), 0);
    for (const uint32_t p : request.roi) {
      if (p >= P) return InvalidArgument(str("no patch ", p, " (the bundle has ", P, ")"));
      inRoi[p] = 1;
    }
    for (uint32_t p = 0; p < P; ++p)
      if (inRoi[p])
        for (const uint32_t s : decoder->streamsOfPatch(p)) roiStream[s] = 1;
    for (uint32_t s = 0; s < index.streamCount(); ++s) otherStream[s] = !roiStream[s];
    grant = fetchGrants(index, budget, &roiStream);
    mesh.patchDepth = std::vector<int>(P, request.depth);
    for (uint32_t p = 0; p < P; ++p)
      if (!inRoi[p]) mesh.patchDepth[p] = request.others == OthersMode::kBase ? 0 : -1;
    if (request.others == OthersMode::kBytes) {
      const std::vector<uint64_t> more = fetchGrants(index, request.othersBytes, &otherStream);
      for (uint32_t s = 0; s < grant.size(); ++s) grant[s] += more[s];
    }
  }
  uint64_t used = fixed;
  for (uint32_t s = 0; s < index.streamCount(); ++s) {
    if (grant[s] == 0) continue;
    PW_RETURN_IF_ERROR(feedOrDrop(decoder, s, data, grant[s], report));
    used += grant[s];
  }
  if (report) report->bytesUsed = used;
  return mesh;
}

}  // namespace patchwave
