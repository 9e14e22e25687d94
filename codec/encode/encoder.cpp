// encodeBundle: the stages of stages.h, in order.
#include <cmath>
#include <optional>

#include "core/progress.h"
#include "encode/stages.h"
#include "wavelet/transform.h"

namespace patchwave {
namespace {

Status checkOptions(const SemiRegularMesh& sr, const EncodeOptions& o) {
  const int targets = (o.targetBytes > 0) + (o.targetBpv > 0) + (o.targetPsnr > 0);
  if (targets > 1) return InvalidArgument("give at most one of bytes, bits per vertex and PSNR");
  if (!(o.relativeStep >= 0) || o.relativeStep > 1) return InvalidArgument("relative step must be in [0, 1]");
  if (!(o.fullPsnr >= 0)) return InvalidArgument("the full stream's PSNR must be at least 0");
  if (sr.levels < 1) return InvalidArgument("the mesh has no subdivision levels to code");
  const double diagonal = boundingBox(sr.positions).diagonal();
  if (!(diagonal > 0) || !std::isfinite(diagonal))
    return InvalidArgument("the mesh has no extent (every vertex at one point) or a position that is not finite");
  if (o.exactBits < kMinExactBits || o.exactBits > kMaxExactBits)
    return InvalidArgument("exact tail bits must be in " + std::to_string(kMinExactBits) + ".." +
                           std::to_string(kMaxExactBits));
  if (!(o.exactPrefixShare >= 0)) return InvalidArgument("the share before the exact tail must be at least 0");
  return Status::Ok();
}

// True when the header, index and base alone (streams cut to nothing) cost more than an
// exact tail of `exactBytes` leaves them: the bundle is then better exact-only.
bool prefixExceedsShare(const EncodeOptions& o, uint64_t exactBytes, uint64_t prefixBytes) {
  return double(prefixBytes) > o.exactPrefixShare * double(exactBytes);
}

// The least header, index and base bytes of a bundle over `base`, before its streams are
// coded: the header, the index's fixed mesh description and the base chunk.
uint64_t leastPrefixBytes(const encode::CodedBase& base) {
  constexpr uint64_t kMeshDescription = 100, kBaseChunkWrapper = 8;
  return kBundleHeaderSize + kMeshDescription + kBaseChunkWrapper + base.draco.size();
}

// What the exact mesh is made of: the user's mesh, or the semi-regular one if it is that.
StatusOr<encode::ExactMesh> exactMeshOf(const SemiRegularMesh& sr, const EncodeOptions& o, const EncodeSource& source) {
  if (source.reference) return encode::codeExactMesh(*source.reference, o.exactBits, o.threads);
  auto mesh = toTriMesh(sr);
  if (!mesh.ok()) return mesh.status();
  return encode::codeExactMesh(*mesh, o.exactBits, o.threads);
}

// The tail's second automatic reason, once the streams are coded: a remesh that meets its
// target may still take more bytes, header, index, base and streams whole, than an
// exact-only bundle of the input (at its higher fidelity): small models and CAD parts
// do, where a patch's index entry weighs next to its stream. A Draco encode at the tail's
// precision decides (milliseconds); only then is the tail measured.
Status tailWhenSmaller(const EncodeOptions& o, const EncodeSource& source, uint64_t wholeBytes,
                       encode::ExactDecision* decision, std::optional<encode::ExactMesh>* exact) {
  if (*exact || o.exact != ExactTail::kAuto || !source.hasRemesh || !source.reference) return Status::Ok();
  if (o.targetBytes > 0 || o.targetBpv > 0 || o.targetPsnr > 0) return Status::Ok();
  auto draco = encode::encodeExactDraco(*source.reference, o.exactBits);
  if (!draco.ok()) return draco.status();
  // An exact-only bundle: the Draco bytes, the header and the index of one empty patch.
  constexpr uint64_t kExactOnlyIndex = 130;
  const uint64_t exactOnlyBytes = kBundleHeaderSize + kExactOnlyIndex + draco->size();
  if (exactOnlyBytes >= wholeBytes) return Status::Ok();
  auto coded = encode::measureExactMesh(*source.reference, std::move(draco).value(), o.exactBits, o.threads);
  if (!coded.ok()) return coded.status();
  *exact = std::move(coded).value();
  decision->tail = true;
  decision->why += ", but Draco of the input takes " + encode::groupedBytes((*exact)->draco.size()) +
                   ", fewer than the " + encode::groupedBytes(wholeBytes) + " of the bundle with the streams whole";
  return Status::Ok();
}

}  // namespace

StatusOr<std::vector<uint8_t>> encodeBundle(const SemiRegularMesh& sr, const EncodeOptions& o,
                                            const EncodeSource& source, EncodeReport* report) {
  EncodeReport local;
  EncodeReport& rep = report ? *report : local;
  rep = EncodeReport{};
  PW_RETURN_IF_ERROR(checkOptions(sr, o));

  StageProgress progress(o.progress);
  progress.start(Stage::kBaseCoding);
  const encode::Precision precision = encode::choosePrecision(sr, o, source);
  rep.precision = precision.why;
  auto base = encode::codeBase(sr, precision.baseBits, &rep.notes);
  if (!base.ok()) return base.status();
  encode::ExactDecision decision = encode::decideExactTail(o, source);
  const bool userTarget = o.targetBytes > 0 || o.targetBpv > 0 || o.targetPsnr > 0;
  std::optional<encode::ExactMesh> exact;
  if (decision.tail) {
    auto coded = exactMeshOf(sr, o, source);
    if (!coded.ok()) return coded.status();
    exact = std::move(coded).value();
    // Exact-only at once when even the base does not fit in front of the tail.
    if (!userTarget && prefixExceedsShare(o, exact->draco.size(), leastPrefixBytes(*base)))
      return encode::exactOnlyBundle(
          *exact, o, source, decision.why + ", and the " + encode::prefixTooLarge(leastPrefixBytes(*base), true, o),
          &rep);
  }
  progress.start(Stage::kPartition);
  auto partition = encode::choosePartition(sr, *base, o);
  if (!partition.ok()) return partition.status();

  progress.start(Stage::kStreamCoding);
  const QuantizerParams params{precision.step, o.normalShift};
  const FractionSink streams = progress.fractions();  // the adaptive chain codes them again
  auto coding = encode::codeStreams(*base, *partition, std::vector<WaveletFilter>(partition->patchCount(), o.filter),
                                    params, o.adaptive ? partOf(streams, 0, 0.3) : streams);
  if (o.adaptive && coding.ok())
    coding = encode::chooseFilters(*base, params, o.filter, std::move(coding).value(), &*partition, &rep.notes);
  if (!coding.ok()) return coding.status();
  if (coding->streams[0].params.step > params.step)
    rep.notes.push_back("step raised " + std::to_string(std::log2(coding->streams[0].params.step / params.step)) +
                        " octaves, to the finest at which every detail stays within the coder's range");
  rep.patches = coding->layout->patchCount();
  rep.seams = coding->layout->seamCount();
  rep.normalShare = detailStatistics(base->hierarchy, coding->details).overall.normalShare();
  rep.fullStreamBytes = coding->fullBytes();

  progress.start(Stage::kCalibration);
  encode::RateModel model(*base, *coding);
  PW_RETURN_IF_ERROR(model.calibrate(o.threads, progress.fractions()));
  progress.start(Stage::kRateControl);
  // Without a tail yet, the draft without one sizes the whole bundle for the tail's second
  // reason, and is the bundle's draft unless that reason adds the tail.
  std::optional<encode::BundleDraft> draft;
  if (!exact) {
    draft.emplace(sr, o, source, *base, *partition, *coding);
    std::vector<uint64_t> whole(coding->streams.size());
    for (size_t s = 0; s < whole.size(); ++s) whole[s] = coding->streams[s].stream.bytes.size();
    const uint64_t wholeBytes = draft->fixedBytes(whole, rep.fullStreamBytes, model) + rep.fullStreamBytes;
    PW_RETURN_IF_ERROR(tailWhenSmaller(o, source, wholeBytes, &decision, &exact));
  }
  if (exact) {
    const ExactRecord record{ExactKind::kTail, uint8_t(exact->bits), uint32_t(exact->decoded.positions.size()),
                             uint32_t(exact->decoded.triangles.size()), float(exact->rms)};
    draft.emplace(sr, o, source, *base, *partition, *coding, record, &exact->draco);
  }
  if (exact && !userTarget) {
    // The header, index and base with no stream bytes: the least a preview costs.
    const uint64_t prefixBytes = draft->fixedBytes(std::vector<uint64_t>(coding->streams.size(), 0), 0, model);
    if (prefixExceedsShare(o, exact->draco.size(), prefixBytes))
      return encode::exactOnlyBundle(*exact, o, source,
                                     decision.why + ", and the " + encode::prefixTooLarge(prefixBytes, false, o), &rep);
  }
  auto rate = encode::controlRate(o, source, *base, *coding, model, exact ? exact->draco.size() : 0, &*draft,
                                  &rep.notes, progress.fractions());
  if (!rate.ok()) return rate.status();
  rep.measuredPsnr = rate->measuredPsnr;
  rep.estimatedPsnr = rate->estimatedPsnr;
  if (exact) {
    rep.exactBytes = exact->draco.size();
    rep.exactPsnr = exact->psnr;
    rep.exact = encode::exactSentence(*exact, false, decision.why);
  } else {
    rep.exact = "exact tail: none: " + decision.why;
  }
  progress.start(Stage::kAssembly);
  auto bundle = draft->assemble(*rate, model, &rep);
  if (bundle.ok()) progress.finish();
  return bundle;
}

}  // namespace patchwave
