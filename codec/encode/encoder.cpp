// encodeBundle: the stages of stages.h, in order.
#include "core/progress.h"
#include "encode/stages.h"
#include "wavelet/transform.h"

namespace patchwave {

StatusOr<std::vector<uint8_t>> encodeBundle(const SemiRegularMesh& sr, const EncodeOptions& o,
                                            const EncodeSource& source, EncodeReport* report) {
  EncodeReport local;
  EncodeReport& rep = report ? *report : local;
  rep = EncodeReport{};
  const int targets = (o.targetBytes > 0) + (o.targetBpv > 0) + (o.targetPsnr > 0);
  if (targets > 1) return InvalidArgument("give at most one of bytes, bits per vertex and PSNR");
  if (!(o.relativeStep > 0) || o.relativeStep > 1) return InvalidArgument("relative step must be in (0, 1]");
  if (sr.levels < 1) return InvalidArgument("the mesh has no subdivision levels to code");

  StageProgress progress(o.progress);
  progress.start(Stage::kBaseCoding);
  auto base = encode::codeBase(sr, o.basePositionBits, &rep.notes);
  if (!base.ok()) return base.status();
  progress.start(Stage::kPartition);
  auto partition = encode::choosePartition(sr, *base, o);
  if (!partition.ok()) return partition.status();

  progress.start(Stage::kStreamCoding);
  const QuantizerParams params{o.relativeStep * boundingBox(sr.positions).diagonal(), o.normalShift};
  const FractionSink streams = progress.fractions();  // the adaptive chain codes them again
  auto coding = encode::codeStreams(*base, *partition, std::vector<WaveletFilter>(partition->patchCount(), o.filter),
                                    params, o.adaptive ? partOf(streams, 0, 0.3) : streams);
  if (o.adaptive && coding.ok())
    coding = encode::chooseFilters(*base, params, o.filter, std::move(coding).value(), &*partition, &rep.notes);
  if (!coding.ok()) return coding.status();
  rep.patches = coding->layout->patchCount();
  rep.seams = coding->layout->seamCount();
  rep.normalShare = detailStatistics(base->hierarchy, coding->details).overall.normalShare();
  rep.fullStreamBytes = coding->fullBytes();

  progress.start(Stage::kCalibration);
  encode::RateModel model(*base, *coding);
  PW_RETURN_IF_ERROR(model.calibrate(o.threads, progress.fractions()));
  progress.start(Stage::kRateControl);
  encode::BundleDraft draft(sr, o, source, *base, *partition, *coding);
  auto rate = encode::controlRate(o, source, *base, *coding, model, &draft, &rep.notes, progress.fractions());
  if (!rate.ok()) return rate.status();
  rep.measuredPsnr = rate->measuredPsnr;
  rep.estimatedPsnr = rate->estimatedPsnr;
  progress.start(Stage::kAssembly);
  auto bundle = draft.assemble(*rate, model, &rep);
  if (bundle.ok()) progress.finish();
  return bundle;
}

}  // namespace patchwave
