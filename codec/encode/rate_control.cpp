// Stage 6: how much of each stream goes in. A byte or bit-rate target spends what the
// header, index and base leave, in the fetch order; a PSNR target takes the first budget
// whose estimate meets it, then checks by measurement and moves on while it falls short.
// In front of an exact tail (and without a target), the part before the tail costs a
// share of the tail, and no more than reaches the remesh's own error.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "encode/stages.h"
#include "patchwave/metric.h"

namespace patchwave::encode {
namespace {

// Measured decodings of a PSNR target after the first, at most.
constexpr int kMaxAttempts = 8;

// The coded mesh, the reference when the caller gives none.
TriMesh codedMesh(const CodedBase& base) {
  return TriMesh{base.positions, base.hierarchy.faces(base.hierarchy.levels())};
}

// PSNR against the reference from the calibrated estimate, the remeshing error added in
// quadrature.
double estimatedPsnr(const RateModel& model, double referenceDiagonal, double remeshRms, double budget,
                     const std::vector<uint64_t>& grant) {
  const double coding = model.rms(budget, model.totalError(grant));
  return psnrOf(referenceDiagonal, std::sqrt(coding * coding + remeshRms * remeshRms));
}

StatusOr<RateCut> cutToBytes(uint64_t targetBytes, const StreamCoding& coding, const RateModel& model,
                             BundleDraft* draft) {
  std::vector<uint64_t> full(coding.streams.size());
  for (size_t s = 0; s < full.size(); ++s) full[s] = coding.streams[s].stream.bytes.size();
  // The largest the index gets (every stream whole): what a byte budget holds first. A
  // budget below it starts from no stream bytes (the smallest index) if that fits.
  const size_t fixedBytes = draft->fixedBytes(full, coding.fullBytes(), model);
  RateCut r;
  if (targetBytes >= fixedBytes) {
    r.budget = targetBytes - fixedBytes;
    r.cut = model.grants(r.budget);
  } else {
    r.cut.assign(full.size(), 0);
    const size_t least = draft->fixedBytes(r.cut, 0, model);
    if (targetBytes < least)
      return InvalidArgument("a budget of " + std::to_string(targetBytes) + " bytes does not hold the " +
                             std::to_string(least) + "-byte header, index and base mesh");
  }
  // Cut streams keep fewer points: spend what the smaller index leaves, while it fits.
  for (int round = 0; round < 3; ++round) {
    const uint64_t used = draft->fixedBytes(r.cut, r.budget, model);
    if (used >= targetBytes || targetBytes - used <= r.budget) break;
    const uint64_t more = targetBytes - used;
    const std::vector<uint64_t> wider = model.grants(more);
    uint64_t total = draft->fixedBytes(wider, more, model);
    for (const uint64_t c : wider) total += c;
    if (total > targetBytes) break;
    r.budget = more;
    r.cut = wider;
  }
  return r;
}

StatusOr<RateCut> cutToPsnr(double target, unsigned threads, const TriMesh& reference, double diagonal,
                            double remeshRms, const CodedBase& base, const StreamCoding& coding, const RateModel& model,
                            std::vector<std::string>* notes, const FractionSink& progress) {
  const uint64_t fullBytes = coding.fullBytes();
  uint64_t budget = 64;
  while (budget < fullBytes && estimatedPsnr(model, diagonal, remeshRms, double(budget), model.grants(budget)) < target)
    budget += budget / 16 + 1;
  budget = std::min(budget, fullBytes);
  RateCut r;
  for (int attempt = 0;; ++attempt) {
    auto decoded = decodeGrants(base, coding, model.grants(budget));
    if (!decoded.ok()) return decoded.status();
    MetricOptions metric;
    metric.threads = threads;
    metric.progress = partOf(progress, double(attempt) / (kMaxAttempts + 1), double(attempt + 1) / (kMaxAttempts + 1));
    auto d = surfaceDistance(reference, *decoded, metric);
    if (!d.ok()) return d.status();
    r.measuredPsnr = d->psnr;
    if (d->psnr >= target || budget >= fullBytes || attempt == kMaxAttempts) break;
    budget = std::min(fullBytes, budget + budget / 8 + 1);
  }
  if (r.measuredPsnr < target)
    notes->push_back("PSNR target " + std::to_string(target) + " dB not reached: " + std::to_string(r.measuredPsnr) +
                     " dB");
  r.budget = budget;
  r.cut = model.grants(budget);
  return r;
}

// Bytes before an exact tail of `exactBytes`: its share (EncodeOptions::exactPrefixShare),
// or less when fewer stream bytes reach the remesh's own error against the input (within
// kRemeshKneeDb: more would refine the remesh, not the input).
constexpr double kRemeshKneeDb = 0.25;
uint64_t bytesBeforeTail(const EncodeOptions& o, uint64_t exactBytes, double diagonal, double remeshRms,
                         const StreamCoding& coding, const RateModel& model, BundleDraft* draft) {
  const uint64_t share = uint64_t(std::floor(o.exactPrefixShare * double(exactBytes)));
  if (!(remeshRms > 0)) return share;
  const double knee = psnrOf(diagonal, remeshRms) - kRemeshKneeDb;
  const uint64_t fullBytes = coding.fullBytes();
  uint64_t budget = 64;
  while (budget < fullBytes && estimatedPsnr(model, diagonal, remeshRms, double(budget), model.grants(budget)) < knee)
    budget += budget / 16 + 1;
  budget = std::min(budget, fullBytes);
  const std::vector<uint64_t> grant = model.grants(budget);
  uint64_t kneeBytes = draft->fixedBytes(grant, budget, model);
  for (const uint64_t g : grant) kneeBytes += g;
  return std::min(share, kneeBytes);
}

}  // namespace

StatusOr<RateCut> controlRate(const EncodeOptions& o, const EncodeSource& source, const CodedBase& base,
                              const StreamCoding& coding, const RateModel& model, uint64_t exactBytes,
                              BundleDraft* draft, std::vector<std::string>* notes, const FractionSink& progress) {
  const TriMesh coded = codedMesh(base);
  const TriMesh& reference = source.reference ? *source.reference : coded;
  const double diagonal = boundingBox(reference.positions).diagonal();
  uint64_t targetBytes = o.targetBytes;
  if (o.targetBpv > 0) targetBytes = uint64_t(std::floor(o.targetBpv * draft->index().inputVertices / 8.0));
  if (exactBytes > 0 && targetBytes == 0 && !(o.targetPsnr > 0))
    targetBytes = bytesBeforeTail(o, exactBytes, diagonal, source.remeshRms, coding, model, draft);
  StatusOr<RateCut> r = RateCut{};
  if (targetBytes > 0) {
    r = cutToBytes(targetBytes, coding, model, draft);
  } else if (o.targetPsnr > 0) {
    r = cutToPsnr(o.targetPsnr, o.threads, reference, diagonal, source.remeshRms, base, coding, model, notes, progress);
  } else {
    for (const CodedStream& c : coding.streams) r->cut.push_back(c.stream.bytes.size());
    r->budget = coding.fullBytes();
  }
  if (!r.ok()) return r;
  uint64_t kept = 0;
  for (const uint64_t c : r->cut) kept += c;
  r->estimatedPsnr = estimatedPsnr(model, diagonal, source.remeshRms, double(kept), r->cut);
  return r;
}

}  // namespace patchwave::encode
