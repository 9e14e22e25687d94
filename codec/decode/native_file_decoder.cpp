// Whole-file and selective decoding natively: file_decoder.cpp's steps around the base
// chunk decoded by libdraco. Native only (patchwave_codec links Draco).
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

}  // namespace

StatusOr<TriMesh> decodeBaseChunk(const uint8_t* chunk, size_t size) {
  auto draco = baseChunkDraco(chunk, size);
  if (!draco.ok()) return draco.status();
  return decodeBaseMesh(draco->data, draco->size);
}

StatusOr<TriMesh> decodeBundleFile(const std::vector<uint8_t>& file, uint64_t maxBytes, int depth,
                                   DecodeReport* report) {
  const size_t size = size_t(std::min<uint64_t>(file.size(), maxBytes));
  auto opened = openWithBase(file.data(), size);
  if (!opened.ok()) return opened.status();
  const BundleIndex& index = opened->decoder.index();
  // A short file is a prefix (an interrupted download); bytes past the end are ignored.
  if (report && index.fileSize != file.size() && maxBytes >= file.size())
    report->notes.push_back("file of " + std::to_string(file.size()) + " bytes, the bundle has " +
                            std::to_string(index.fileSize) +
                            (file.size() < index.fileSize ? ": decoded as a prefix" : ": the rest ignored"));
  PW_RETURN_IF_ERROR(feedBundleFile(&opened->decoder, file.data(), size, report));
  return opened->decoder.mesh(depth);
}

StatusOr<PatchMesh> decodeBundleSelective(const std::vector<uint8_t>& file, const SelectiveDecode& request,
                                          DecodeReport* report) {
  auto opened = openWithBase(file.data(), file.size());
  if (!opened.ok()) return opened.status();
  auto mesh = feedSelective(&opened->decoder, file.data(), request, report);
  if (!mesh.ok()) return mesh.status();
  return opened->decoder.mesh(*mesh);
}

}  // namespace patchwave
