// `patchwave segment IN -o OUT.ply`: patches of base faces by wavelet roughness, written
// as face colours, with the paper's Table 1 for both aggregation rules.
#include <cstdio>
#include <memory>
#include <string>

#include "command_util.h"
#include "commands.h"
#include "patchwave/io.h"
#include "patchwave/segment.h"
#include "patchwave/semi_regular.h"

namespace patchwave::tools {

namespace {

struct SegmentCommand {
  std::string input, output;
  int rule = 1;
  SegmentOptions options;
  std::string filterName = "butterfly";
  int maxLevels = kMaxLevels;
};

// The semi-regular structure of a mesh, or a Failure saying why it has none.
SemiRegularMesh semiRegularOrFail(const TriMesh& mesh, const std::string& path, int maxLevels, const std::string& why) {
  auto sr = detectSubdivision(mesh, maxLevels);
  if (!sr.ok()) throw Failure{path + ": " + sr.status().message()};
  if (sr->levels == 0) throw Failure{path + ": no subdivision connectivity found (not a semi-regular mesh); " + why};
  return std::move(sr).value();
}

// The paper's Table 1 for one mesh, both rules, then what each rule segmented on.
void printSegmentTable(const std::string& name, const Partition* byRule[2]) {
  const SegmentStatistics& a = byRule[0]->stats;
  const SegmentStatistics& b = byRule[1]->stats;
  std::printf("  %-24s %8s %8s %9s %8s %9s %8s\n", "", "# vtx", "# face", "# reg. 1", "% rough", "# reg. 2", "% rough");
  std::printf("  %-24s %8zu %8zu %9zu %7.1f%% %9zu %7.1f%%\n", name.c_str(), a.vertices, a.faces, a.regions,
              100 * a.roughShare, b.regions, 100 * b.roughShare);
  for (int r = 0; r < 2; ++r) {
    const SegmentStatistics& s = byRule[r]->stats;
    std::printf(
        "  rule %d: classified on level %d: %zu regions, %.1f%% rough faces there; %zu small patches merged, "
        "%zu pieces cut from large ones\n",
        r + 1, s.supportLevel, s.supportRegions, 100 * s.supportRoughShare, s.mergedRegions, s.splitRegions);
  }
}

void printSegmentation(const SegmentCommand& c, const SemiRegularMesh& sr, const Partition partitions[2]) {
  std::printf("%s: %d levels over %u base vertices, %zu base faces; %s filter, %d clusters\n", c.input.c_str(),
              sr.levels, sr.baseVertexCount, sr.baseFaces.size(), c.filterName.c_str(), c.options.clusters);
  const Partition* byRule[2] = {&partitions[0], &partitions[1]};
  printSegmentTable(c.input.substr(c.input.find_last_of('/') + 1), byRule);
  const Partition& chosen = partitions[c.rule - 1];
  size_t smooth = 0;
  for (uint8_t cluster : chosen.clusterOfPatch) smooth += cluster == 0;
  std::printf("%s: rule %d, %zu patches (%zu smooth, %zu rough), smooth darker\n", c.output.c_str(), c.rule,
              chosen.patchCount(), smooth, chosen.patchCount() - smooth);
}

void runSegment(const SegmentCommand& c) {
  if (formatFromPath(c.output) != MeshFormat::kPly)
    throw Failure{c.output + ": patch colours are per face, which only PLY holds"};
  const TriMesh mesh = orFail(readMesh(c.input));
  const SemiRegularMesh sr =
      semiRegularOrFail(mesh, c.input, c.maxLevels, "segmentation needs wavelet levels to measure roughness");
  // Both rules, for the table; the chosen one is written.
  Partition partitions[2];
  SegmentOptions options = c.options;
  for (int r = 0; r < 2; ++r) {
    options.rule = r == 0 ? AggregationRule::kFirstLevel : AggregationRule::kCoarsest;
    partitions[r] = orFail(segmentSurface(sr, filterOf(c.filterName), options), c.input);
  }
  WriteOptions write;
  write.faceColors = patchFaceColors(partitions[c.rule - 1], sr.levels);
  orFail(writeMesh(c.output, orFail(toTriMesh(sr), c.input), write));
  printSegmentation(c, sr, partitions);
}

}  // namespace

Command addSegmentCommand(CLI::App& app) {
  auto c = std::make_shared<SegmentCommand>();
  CLI::App* segment = app.add_subcommand("segment", "Segment a semi-regular mesh into patches by wavelet roughness");
  segment->add_option("IN", c->input, "Semi-regular mesh (subdivision connectivity, any vertex order)")->required();
  segment->add_option("-o,--output", c->output, "PLY to write: the finest mesh, faces coloured by patch")->required();
  segment
      ->add_option("--rule", c->rule,
                   "Patches written: rule 1 (first resolution level, projected to the base) "
                   "or 2 (base level); the table shows both")
      ->check(CLI::IsMember({1, 2}));
  segment->add_option("--clusters", c->options.clusters, "K-means clusters (smooth to rough)")
      ->check(CLI::Range(1, 16));
  segment->add_option("--filter", c->filterName, "Prediction filter of the analysis")
      ->check(CLI::IsMember({"butterfly", "linear"}));
  addMaxLevelsOption(segment, &c->maxLevels);
  addPatchSizeOptions(segment, &c->options.sizes);
  segment->add_flag("--polar-angle", c->options.polarAngle, "Classify by the details' angle with the normal too");
  return {segment, [c] { runSegment(*c); }};
}

}  // namespace patchwave::tools
