// Stage 4: the details of every patch by its filter, and one embedded zerotree stream
// per patch and per seam.
#include <algorithm>

#include "encode/stages.h"

namespace patchwave::encode {

uint64_t StreamCoding::cost() const { return 20 * streams.size() + fullBytes(); }

uint64_t StreamCoding::fullBytes() const {
  uint64_t bytes = 0;
  for (const CodedStream& c : streams) bytes += c.stream.bytes.size();
  return bytes;
}

Status codeStream(const Hierarchy& h, const PatchLayout& layout, uint32_t s, const std::vector<Vec3>& details,
                  const QuantizerParams& params, CodedStream* out) {
  if (!out->tree) {
    auto tree = layout.tree(h, s);
    if (!tree.ok()) return tree.status();
    out->tree = std::make_shared<const CoefficientTree>(std::move(tree).value());
  }
  auto q = quantizeTree(*out->tree, details, params);
  if (!q.ok()) return q.status();
  auto coded = encodeZerotree(*out->tree, *q);
  if (!coded.ok()) return coded.status();
  out->stream = std::move(coded).value();
  // The header goes to the index record: points count chunk bytes.
  constexpr size_t kHeader = ZerotreeDecoder::kHeaderSize;
  std::vector<uint8_t>& bytes = out->stream.bytes;
  std::copy(bytes.begin(), bytes.begin() + kHeader, out->header.begin());
  bytes.erase(bytes.begin(), bytes.begin() + kHeader);
  for (TruncationPoint& p : out->stream.points) p.bytes = p.bytes > kHeader ? p.bytes - kHeader : 0;
  out->params = params;
  return Status::Ok();
}

StatusOr<StreamCoding> codeStreams(const CodedBase& base, const PatchPartition& partition,
                                   std::vector<WaveletFilter> filters, const QuantizerParams& params,
                                   const FractionSink& progress) {
  const Hierarchy& h = base.hierarchy;
  auto layout = PatchLayout::build(h, partition.patchOfBaseFace, partition.patchCount());
  if (!layout.ok()) return layout.status();
  StreamCoding c;
  c.layout = std::make_unique<PatchLayout>(std::move(layout).value());
  c.filters = std::move(filters);
  c.details = analyzePatches(h, *c.layout, base.positions, c.filters);
  QuantizerParams fitting = params;
  fitting.step = std::max(params.step, leastStep(h, c.details, params.normalShift));
  c.streams.resize(c.layout->streamCount());
  for (uint32_t s = 0; s < c.streams.size(); ++s) {
    if (progress) progress(double(s) / double(c.streams.size()));
    PW_RETURN_IF_ERROR(codeStream(h, *c.layout, s, c.details, fitting, &c.streams[s]));
  }
  return c;
}

}  // namespace patchwave::encode
