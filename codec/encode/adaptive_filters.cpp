// Stage 4, adaptive: a filter per patch (the paper's adaptive chain), where it pays.
#include <string>

#include "core/disjoint_sets.h"
#include "encode/stages.h"

namespace patchwave::encode {
namespace {

const char* filterName(WaveletFilter f) { return f == WaveletFilter::kButterfly ? "Butterfly" : "linear"; }

// Per patch, the filter whose stream is smaller at the same step. A patch's filter
// touches only its own details (its stencils see its own vertices, its seams' and the
// base), so each patch picks independently.
Status pickPerPatch(const CodedBase& base, const QuantizerParams& params, WaveletFilter preferred,
                    StreamCoding* coding) {
  const PatchLayout& layout = *coding->layout;
  const uint32_t P = layout.patchCount();
  const WaveletFilter other =
      preferred == WaveletFilter::kButterfly ? WaveletFilter::kLinear : WaveletFilter::kButterfly;
  const std::vector<Vec3> alternative =
      analyzePatches(base.hierarchy, layout, base.positions, std::vector<WaveletFilter>(P, other));
  for (uint32_t p = 0; p < P; ++p) {
    CodedStream trial;
    trial.tree = coding->streams[p].tree;
    PW_RETURN_IF_ERROR(codeStream(base.hierarchy, layout, p, alternative, params, &trial));
    if (trial.stream.bytes.size() < coding->streams[p].stream.bytes.size()) {
      coding->streams[p] = std::move(trial);
      coding->filters[p] = other;
    }
  }
  for (uint32_t k = 0; k < coding->details.size(); ++k) {
    const uint32_t owner = layout.owner(k);  // a stream: patches first, then seams
    if (owner < P && coding->filters[owner] == other) coding->details[k] = alternative[k];
  }
  return Status::Ok();
}

// Patches merged where neighbours chose the same filter (connected through seams whose
// two sides agree): patches numbered by their first old patch; a merged patch keeps its
// cluster when all its parts share it. Returns the filters of the merged patches.
std::vector<WaveletFilter> mergeAlike(const PatchLayout& layout, const std::vector<WaveletFilter>& filters,
                                      PatchPartition* partition) {
  const uint32_t P = layout.patchCount();
  DisjointSets alike(P);
  for (uint32_t s = 0; s < layout.seamCount(); ++s) {
    const auto [a, b] = layout.seam(s).patch;
    if (filters[a] == filters[b]) alike.unite(a, b);
  }
  std::vector<uint32_t> patchOf(P, kNone), idOfRoot(P, kNone);
  std::vector<uint8_t> clusters;
  std::vector<WaveletFilter> merged;
  for (uint32_t p = 0; p < P; ++p) {
    const uint32_t r = alike.find(p);
    if (idOfRoot[r] == kNone) {
      idOfRoot[r] = uint32_t(merged.size());
      merged.push_back(filters[p]);
      clusters.push_back(partition->clusterOfPatch[p]);
    } else if (clusters[idOfRoot[r]] != partition->clusterOfPatch[p]) {
      clusters[idOfRoot[r]] = 255;
    }
    patchOf[p] = idOfRoot[r];
  }
  for (uint32_t& f : partition->patchOfBaseFace) f = patchOf[f];
  partition->clusterOfPatch = clusters;
  return merged;
}

}  // namespace

StatusOr<StreamCoding> chooseFilters(const CodedBase& base, const QuantizerParams& params, WaveletFilter preferred,
                                     StreamCoding coding, PatchPartition* partition, std::vector<std::string>* notes) {
  PW_RETURN_IF_ERROR(pickPerPatch(base, params, preferred, &coding));
  // Neighbours that chose the same treatment gain nothing from their border: it costs
  // index bytes, a seam stream and one-sided predictions. They merge, and the merged
  // partition is coded again (with one treatment everywhere, the global chain).
  const uint32_t P = coding.layout->patchCount();
  const std::vector<WaveletFilter> merged = mergeAlike(*coding.layout, coding.filters, partition);
  if (merged.size() < P) {
    notes->push_back("adaptive: " + std::to_string(P) + " patches merged into " + std::to_string(merged.size()) +
                     " of distinct filters");
    auto recoded = codeStreams(base, *partition, merged, params);
    if (!recoded.ok()) return recoded.status();
    coding = std::move(recoded).value();
  }
  // Patches of different filters must also beat one patch of either filter: of the
  // three, the fewest bytes for the same step (each single is tried, the cheaper wins).
  const uint32_t mixed = coding.layout->patchCount();
  if (mixed <= 1) return coding;
  const PatchPartition one{std::vector<uint32_t>(partition->patchOfBaseFace.size(), 0), {255}};
  for (const WaveletFilter f : {WaveletFilter::kButterfly, WaveletFilter::kLinear}) {
    auto single = codeStreams(base, one, {f}, params);
    if (!single.ok()) return single.status();
    if (single->cost() >= coding.cost()) continue;
    notes->push_back("adaptive: one patch of the " + std::string(filterName(f)) + " filter codes in fewer bytes than " +
                     std::to_string(mixed) + " patches of both" +
                     (coding.layout->patchCount() == 1 ? " and one of the other filter" : ""));
    *partition = one;
    coding = std::move(single).value();
  }
  return coding;
}

}  // namespace patchwave::encode
