// The encoder: base through Draco, details through the wavelet transform and one
// embedded zerotree stream, a rate target met by cutting the stream, and a truncation
// table calibrated against the measured surface distance.
#include <algorithm>
#include <cmath>
#include <string>

#include "coding/draco_base.h"
#include "core/byte_io.h"
#include "core/crc32.h"
#include "patchwave/coding.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/metric.h"

namespace patchwave {
namespace {

constexpr size_t kIndexTruncationPoints = 16;  // 8 bytes each, in every bundle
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

// Indices of up to n points spread evenly in log(bytes), always ending with the last.
std::vector<size_t> logSpaced(const std::vector<TruncationPoint>& points, size_t usable, size_t n) {
  std::vector<size_t> out;
  if (usable == 0) return out;
  const double lo = std::log(double(std::max<uint64_t>(points[0].bytes, 1)));
  const double hi = std::log(double(std::max<uint64_t>(points[usable - 1].bytes, 1)));
  for (size_t i = 0; i < n; ++i) {
    const double target = std::exp(lo + (hi - lo) * double(i + 1) / double(n));
    size_t best = 0;
    while (best + 1 < usable && double(points[best + 1].bytes) <= target) ++best;
    if (out.empty() || out.back() != best) out.push_back(best);
  }
  if (out.back() != usable - 1) out.push_back(usable - 1);
  return out;
}

// The surface a decoder gets from the first `bytes` bytes of the stream.
StatusOr<TriMesh> decodePrefix(const Hierarchy& h, const std::vector<Vec3>& base, const ZerotreeStream& stream,
                               uint64_t bytes, const QuantizerParams& params, const WaveletOptions& wavelet) {
  auto decoder = ZerotreeDecoder::create(h, baseRoots(h));
  if (!decoder.ok()) return decoder.status();
  PW_RETURN_IF_ERROR(decoder->feed(stream.bytes.data(), size_t(bytes)));
  if (bytes == stream.bytes.size()) PW_RETURN_IF_ERROR(decoder->finish());
  std::vector<Vec3> details;
  decoder->view().dequantized(params, &details);
  TriMesh m;
  m.positions = synthesize(h, base, details, wavelet);
  m.triangles = h.faces(h.levels());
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

  // 2. Wavelets and 3. the embedded stream.
  WaveletOptions wavelet;
  wavelet.filter = o.filter;
  const std::vector<Vec3> details = analyze(h, positions, wavelet);
  rep.normalShare = detailStatistics(h, details).overall.normalShare();
  const Box3 box = boundingBox(sr.positions);
  const double diagonal = box.diagonal();
  const QuantizerParams params{o.relativeStep * diagonal, o.normalShift};
  auto quantized = quantize(h, details, params);
  if (!quantized.ok()) return quantized.status();
  auto stream = encodeZerotree(h, baseRoots(h), *quantized);
  if (!stream.ok()) return stream.status();
  const std::vector<TruncationPoint>& points = stream->points;
  rep.fullStreamBytes = stream->bytes.size();

  // 4. Calibrate the error estimate against the surface distance to the coded mesh.
  TriMesh codedMesh;
  codedMesh.positions = positions;
  codedMesh.triangles = h.faces(h.levels());
  const std::vector<Vec3> basePositions(positions.begin(), positions.begin() + sr.baseVertexCount);
  MetricOptions quick;
  quick.samples = 2 * codedMesh.triangles.size();
  quick.threads = o.threads;
  Calibration calibration;
  for (size_t i : logSpaced(points, points.size(), kCalibrationPoints)) {
    if (points[i].error <= 0) continue;
    auto decoded = decodePrefix(h, basePositions, *stream, points[i].bytes, params, wavelet);
    if (!decoded.ok()) return decoded.status();
    auto d = surfaceDistance(codedMesh, *decoded, quick);
    if (!d.ok()) return d.status();
    calibration.bytes.push_back(double(points[i].bytes));
    calibration.ratio.push_back(std::max(d->rms * d->rms, 1e-300) / points[i].error);
  }
  const TriMesh& reference = o.reference ? *o.reference : codedMesh;
  const double referenceDiagonal = boundingBox(reference.positions).diagonal();
  auto estimatedRms = [&](size_t i) {
    const double coding = calibration.rms(double(points[i].bytes), points[i].error);
    return std::sqrt(coding * coding + o.remeshRms * o.remeshRms);
  };

  // 5. Rate control: how much of the stream goes in.
  const size_t baseChunkSize = 8 + encodedBase->bytes.size();
  BundleIndex index;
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
  index.chunks.resize(2);
  index.chunks[1].kind = ChunkKind::kPatchStream;
  index.patches.resize(1);
  PatchRecord& patch = index.patches[0];
  patch.chunk = 1;
  patch.filter = uint8_t(o.filter);
  patch.normalShift = uint8_t(o.normalShift);
  patch.step = params.step;
  for (int a = 0; a < 3; ++a) {
    patch.boxMin[a] = float(box.min[a]);
    patch.boxMax[a] = float(box.max[a]);
  }
  patch.truncation.resize(kIndexTruncationPoints + 1);  // sized for the header estimate
  const size_t fixedBytes = writeBundleHeaderAndIndex(index).size() + baseChunkSize;

  uint64_t cut = stream->bytes.size();
  uint64_t targetBytes = o.targetBytes;
  if (o.targetBpv > 0) targetBytes = uint64_t(std::floor(o.targetBpv * index.inputVertices / 8.0));
  if (targetBytes > 0) {
    if (targetBytes < fixedBytes + ZerotreeDecoder::kHeaderSize)
      return InvalidArgument("a budget of " + std::to_string(targetBytes) + " bytes does not hold the " +
                             std::to_string(fixedBytes) + "-byte header, index and base mesh");
    cut = std::min<uint64_t>(cut, targetBytes - fixedBytes);
  } else if (o.targetPsnr > 0) {
    // The first truncation point whose estimate meets the target, then checked by
    // measurement and moved on while it falls short.
    size_t i = 0;
    while (i + 1 < points.size() && psnrOf(referenceDiagonal, estimatedRms(i)) < o.targetPsnr) ++i;
    for (int attempt = 0;; ++attempt) {
      auto decoded = decodePrefix(h, basePositions, *stream, points[i].bytes, params, wavelet);
      if (!decoded.ok()) return decoded.status();
      MetricOptions full;
      full.threads = o.threads;
      auto d = surfaceDistance(reference, *decoded, full);
      if (!d.ok()) return d.status();
      rep.measuredPsnr = d->psnr;
      if (d->psnr >= o.targetPsnr || i + 1 == points.size() || attempt == 8) break;
      const uint64_t next = points[i].bytes + points[i].bytes / 8 + 1;
      while (i + 1 < points.size() && points[i].bytes < next) ++i;
    }
    if (rep.measuredPsnr < o.targetPsnr)
      rep.notes.push_back("PSNR target " + std::to_string(o.targetPsnr) + " dB not reached: " +
                          std::to_string(rep.measuredPsnr) + " dB");
    cut = points[i].bytes;
  }
  const bool complete = cut == stream->bytes.size();

  // 6. The truncation table: log-spaced points of the kept prefix, ending at the cut.
  size_t usable = 0;
  while (usable < points.size() && points[usable].bytes <= cut) ++usable;
  patch.truncation.clear();
  for (size_t i : logSpaced(points, usable, kIndexTruncationPoints))
    patch.truncation.push_back({uint32_t(points[i].bytes), float(estimatedRms(i))});
  if (patch.truncation.empty() || patch.truncation.back().bytes != cut) {
    const size_t last = usable ? usable - 1 : 0;
    patch.truncation.push_back({uint32_t(cut), float(estimatedRms(last))});
  }
  patch.flags = complete ? kPatchStreamComplete : 0;
  rep.estimatedPsnr = psnrOf(referenceDiagonal, patch.truncation.back().rmsError);

  // 7. Assemble: header + index, base chunk, stream chunk.
  ByteWriter baseChunk;
  baseChunk.put(uint8_t(0));  // Draco
  baseChunk.putZeros(3);
  baseChunk.put(uint32_t(encodedBase->bytes.size()));
  baseChunk.putBytes(encodedBase->bytes.data(), encodedBase->bytes.size());
  const size_t headerBytes = writeBundleHeaderAndIndex(index).size();
  index.chunks[0] = {ChunkKind::kBase, crc32(baseChunk.bytes().data(), baseChunk.size()), headerBytes,
                     baseChunk.size()};
  index.chunks[1] = {ChunkKind::kPatchStream, crc32(stream->bytes.data(), size_t(cut)),
                     headerBytes + baseChunk.size(), cut};
  index.fileSize = headerBytes + baseChunk.size() + cut;
  std::vector<uint8_t> file = writeBundleHeaderAndIndex(index);
  file.insert(file.end(), baseChunk.bytes().begin(), baseChunk.bytes().end());
  file.insert(file.end(), stream->bytes.begin(), stream->bytes.begin() + cut);

  rep.bundleBytes = file.size();
  rep.headerBytes = headerBytes;
  rep.baseBytes = baseChunk.size();
  rep.streamBytes = cut;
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
  for (uint32_t p = 0; p < index.patches.size(); ++p) {
    const ChunkRecord& chunk = index.chunks[index.patches[p].chunk];
    if (chunk.offset >= size) continue;
    const uint64_t available = std::min<uint64_t>(chunk.length, size - chunk.offset);
    Status status = decoder->feedPatch(p, file.data() + chunk.offset, size_t(available));
    if (status.ok() && available == chunk.length) status = decoder->finishPatch(p);
    used = std::max(used, chunk.offset + available);
    if (status.ok()) continue;
    // Only this patch is lost: synthesise the others as if it had not arrived.
    PW_RETURN_IF_ERROR(decoder->dropPatch(p));
    if (report) {
      report->damagedPatches.push_back(p);
      report->notes.push_back("patch " + std::to_string(p) + " (chunk " + std::to_string(index.patches[p].chunk) +
                              ") dropped: " + status.message());
    }
  }
  if (report) report->bytesUsed = used;
  return decoder->mesh(depth);
}

}  // namespace patchwave
