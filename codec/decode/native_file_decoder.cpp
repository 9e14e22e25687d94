// Whole-file and selective decoding natively: file_decoder.cpp's steps around the base
// chunk and the exact tail decoded by libdraco. Native only (patchwave_codec links Draco).
#include <algorithm>
#include <string>

#include "coding/draco_base.h"
#include "patchwave/decode.h"

namespace patchwave {
namespace {

// The opened file with its base mesh decoded and set.
StatusOr<OpenedFile> openWithBase(const uint8_t* data, size_t size) {
  auto opened = openBundleFile(data, size);
  if (!opened.ok()) return opened.status();
  auto base = decodeBaseMesh(opened->baseDraco.data, opened->baseDraco.size);
  if (!base.ok()) return base.status();
  PW_RETURN_IF_ERROR(opened->decoder.setBaseMesh(*base));
  return opened;
}

// The exact tail's mesh when the first `size` bytes of the file hold the whole tail and
// `exact` allows it; an empty mesh otherwise, and when the tail is damaged (a note says so).
StatusOr<TriMesh> exactMeshOf(const BundleIndex& index, const uint8_t* data, size_t size, ExactUse exact,
                              DecodeReport* report) {
  const ChunkRecord* tail = index.exactTail();
  if (exact == ExactUse::kNever || !tail || tail->offset + tail->length > size) return TriMesh{};
  auto mesh = decodeExactTail(index, data + tail->offset, size_t(tail->length));
  if (mesh.ok()) {
    if (report) {
      report->exact = true;
      report->bytesUsed = tail->offset + tail->length;
    }
    return mesh;
  }
  // A damaged tail costs only the tail: the streams' surface is decoded instead.
  if (report)
    report->notes.push_back("exact tail (chunk " + std::to_string(index.chunks.size() - 1) +
                            ") dropped: " + mesh.status().message());
  return TriMesh{};
}

}  // namespace

StatusOr<TriMesh> decodeExactTail(const BundleIndex& index, const uint8_t* chunk, size_t size) {
  auto draco = exactTailDraco(index, chunk, size);
  if (!draco.ok()) return draco.status();
  return decodeDracoMesh(draco->data, draco->size, "exact tail");
}

StatusOr<TriMesh> decodeBaseChunk(const uint8_t* chunk, size_t size) {
  auto draco = baseChunkDraco(chunk, size);
  if (!draco.ok()) return draco.status();
  return decodeBaseMesh(draco->data, draco->size);
}

StatusOr<TriMesh> decodeBundleFile(const std::vector<uint8_t>& file, uint64_t maxBytes, int depth, DecodeReport* report,
                                   ExactUse exact) {
  const size_t size = size_t(std::min<uint64_t>(file.size(), maxBytes));
  auto opened = openWithBase(file.data(), size);
  if (!opened.ok()) return opened.status();
  const BundleIndex& index = opened->decoder.index();
  // A short file is a prefix (an interrupted download); bytes past the end are ignored.
  if (report && index.fileSize != file.size() && maxBytes >= file.size())
    report->notes.push_back("file of " + std::to_string(file.size()) + " bytes, the bundle has " +
                            std::to_string(index.fileSize) +
                            (file.size() < index.fileSize ? ": decoded as a prefix" : ": the rest ignored"));
  if (depth < 0) {
    auto mesh = exactMeshOf(index, file.data(), size, exact, report);
    if (!mesh.ok() || !mesh->triangles.empty()) return mesh;
  }
  PW_RETURN_IF_ERROR(feedBundleFile(&opened->decoder, file.data(), size, report));
  if (report) report->exact = index.exact.kind == ExactKind::kBase;
  return opened->decoder.mesh(depth);
}

StatusOr<PatchMesh> decodeBundleSelective(const std::vector<uint8_t>& file, const SelectiveDecode& request,
                                          DecodeReport* report) {
  auto opened = openWithBase(file.data(), file.size());
  if (!opened.ok()) return opened.status();
  const BundleIndex& index = opened->decoder.index();
  // The tail is the last thing a budget buys: all the file, no region of interest.
  if (request.roi.empty() && request.depth < 0 && request.bytes >= index.fileSize) {
    auto exact = exactMeshOf(index, file.data(), file.size(), request.exact, report);
    if (!exact.ok()) return exact.status();
    if (!exact->triangles.empty()) return PatchMesh{std::move(exact).value(), {}};
  }
  auto mesh = feedSelective(&opened->decoder, file.data(), request, report);
  if (!mesh.ok()) return mesh.status();
  if (report) report->exact = index.exact.kind == ExactKind::kBase;
  return opened->decoder.mesh(*mesh);
}

}  // namespace patchwave
