// Stage 2: the exact mesh, the input itself through Draco (FORMAT.md): whether the bundle
// ends with it and why, its bitstream, and the exact-only bundle whose base it is.
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>

#include "coding/draco_base.h"
#include "encode/stages.h"
#include "patchwave/metric.h"

namespace patchwave::encode {
namespace {

std::string percent(double share) {
  char text[32];
  std::snprintf(text, sizeof text, "%g%%", 100.0 * share);
  return text;
}

}  // namespace

std::string decibels(double db) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f dB", db);
  return text;
}

std::string groupedBytes(uint64_t bytes) {
  std::string digits = std::to_string(bytes), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out + " bytes";
}

ExactDecision decideExactTail(const EncodeOptions& o, const EncodeSource& source) {
  if (o.exact == ExactTail::kAlways) return {true, "asked for"};
  if (o.exact == ExactTail::kNever) return {false, "turned off"};
  if (!source.hasRemesh) return {false, "the input is semi-regular, not remeshed"};
  const std::string reaches = "the remesh reaches " + decibels(source.remesh.psnr);
  if (o.exactBelowPsnr > 0 && source.remesh.psnr < o.exactBelowPsnr)
    return {true, reaches + ", below the " + decibels(o.exactBelowPsnr) + " target"};
  return {false, reaches + ", the target is " + decibels(o.exactBelowPsnr)};
}

StatusOr<std::vector<uint8_t>> encodeExactDraco(const TriMesh& input, int bits) {
  // Edgebreaker at speed 0 (valence coding) or at speed 3 (Draco's `-cl 7`, the default
  // of its tools), whichever is smaller: speed 0 wins on larger and CAD meshes, speed 3
  // on small smooth ones, by up to 6 % either way (bench_exact_tail; the corpus's
  // helmet, larger_sphere and pinion). Decoding either costs a few ms a 10k faces.
  std::vector<uint8_t> best;
  for (const int speed : {0, 3}) {
    auto bytes = encodeDracoMesh(input, {bits, speed, false, true}, "exact mesh");
    if (!bytes.ok()) return bytes.status();
    if (best.empty() || bytes->size() < best.size()) best = std::move(bytes).value();
  }
  return best;
}

StatusOr<ExactMesh> measureExactMesh(const TriMesh& input, std::vector<uint8_t> draco, int bits, unsigned threads) {
  auto decoded = decodeDracoMesh(draco.data(), draco.size(), "exact mesh");
  if (!decoded.ok()) return decoded.status();
  MetricOptions metric;
  metric.threads = threads;
  auto d = surfaceDistance(input, *decoded, metric);
  if (!d.ok()) return d.status();
  return ExactMesh{std::move(draco), std::move(decoded).value(), bits, d->rms, d->psnr};
}

StatusOr<ExactMesh> codeExactMesh(const TriMesh& input, int bits, unsigned threads) {
  auto draco = encodeExactDraco(input, bits);
  if (!draco.ok()) return draco.status();
  return measureExactMesh(input, std::move(draco).value(), bits, threads);
}

std::string exactSentence(const ExactMesh& exact, bool only, const std::string& why) {
  return std::string(only ? "exact only: " : "exact tail: ") + std::to_string(exact.bits) + "-bit Draco of the input" +
         (only ? " as the base, " : ", ") + groupedBytes(exact.draco.size()) + " (" + decibels(exact.psnr) +
         "): " + why;
}

std::string prefixTooLarge(uint64_t prefixBytes, bool least, const EncodeOptions& o) {
  return "header, index and base (" + std::string(least ? "at least " : "") + groupedBytes(prefixBytes) +
         ") would take more than " + percent(o.exactPrefixShare) + " of it";
}

StatusOr<std::vector<uint8_t>> exactOnlyBundle(const ExactMesh& exact, const EncodeOptions& o,
                                               const EncodeSource& source, const std::string& why,
                                               EncodeReport* report) {
  // The semi-regular mesh of 0 levels that is the exact mesh, coded as the stages code
  // any other: its base is Draco's mesh, and its one stream has no coefficients.
  const TriMesh& m = exact.decoded;
  SemiRegularMesh sr;
  sr.baseVertexCount = uint32_t(m.positions.size());
  sr.baseFaces = m.triangles;
  sr.positions = m.positions;
  auto hierarchy = Hierarchy::build(sr.baseVertexCount, sr.baseFaces, 0);
  if (!hierarchy.ok())
    return InvalidArgument("exact-only bundle: Draco's mesh of the input is not one the decoders take: " +
                           hierarchy.status().message());
  std::vector<uint32_t> identity(sr.baseVertexCount);
  std::iota(identity.begin(), identity.end(), 0u);
  const CodedBase base{exact.draco, std::move(identity), std::move(hierarchy).value(), m.positions, {}};
  const PatchPartition partition{std::vector<uint32_t>(sr.baseFaces.size(), 0), {255}};
  // No coefficients to quantise: any step serves (the index records it).
  const QuantizerParams params{std::ldexp(boundingBox(m.positions).diagonal(), -16), o.normalShift};
  auto coding = codeStreams(base, partition, {o.filter}, params);
  if (!coding.ok()) return coding.status();
  // The coded mesh is the input, up to Draco's quantisation: no remeshing to record.
  EncodeSource plain;
  plain.inputVertices = source.inputVertices;
  plain.inputFaces = source.inputFaces;
  ExactRecord record{ExactKind::kBase, uint8_t(exact.bits), sr.baseVertexCount, uint32_t(sr.baseFaces.size()),
                     float(exact.rms)};
  const RateModel model(base, *coding);  // nothing to calibrate: no stream bytes
  BundleDraft draft(sr, o, plain, base, partition, *coding, record, {});
  auto file = draft.assemble(RateCut{{0}, 0, 0, 0}, model, report);
  if (!file.ok()) return file;
  report->patches = 1;
  report->exactOnly = true;
  report->exactBytes = exact.draco.size();
  report->exactPsnr = exact.psnr;
  report->estimatedPsnr = exact.psnr;
  report->exact = exactSentence(exact, true, why);
  return file;
}

}  // namespace patchwave::encode

namespace patchwave {

StatusOr<std::vector<uint8_t>> encodeExactBundle(const TriMesh& mesh, const EncodeOptions& o,
                                                 const EncodeSource& source, const std::string& why,
                                                 EncodeReport* report) {
  EncodeReport local;
  EncodeReport& rep = report ? *report : local;
  rep = EncodeReport{};
  auto exact = encode::codeExactMesh(mesh, o.exactBits, o.threads);
  if (!exact.ok()) return exact.status();
  EncodeSource described = source;
  if (!described.inputVertices) described.inputVertices = uint32_t(mesh.positions.size());
  if (!described.inputFaces) described.inputFaces = uint32_t(mesh.triangles.size());
  return encode::exactOnlyBundle(*exact, o, described, why, &rep);
}

}  // namespace patchwave
