// `patchwave encode IN -o OUT.pwb`: a semi-regular mesh (an irregular one is remeshed
// first) into a bundle of patch and seam streams, ending with the exact tail (the input
// through Draco) when asked or when the remesh falls short of its target.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command_util.h"
#include "commands.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/encode.h"
#include "patchwave/io.h"
#include "progress_bar.h"
#include "remesh_command.h"

namespace patchwave::tools {

namespace {

struct EncodeCommand {
  CLI::App* app = nullptr;  // to tell whether --levels was given
  std::string input, output;
  EncodeOptions options;
  std::string filterName = "butterfly", segmentName = "rule1";
  int maxLevels = kMaxLevels;
  RemeshOptions remesh;  // for irregular input
  bool noExact = false;
};

// --segment none|rule1|rule2
Segmentation segmentationOf(const std::string& name) {
  return name == "none" ? Segmentation::kOnePatch : name == "rule2" ? Segmentation::kRule2 : Segmentation::kRule1;
}

// Subdivision connectivity of at most this many levels over a base more than
// kIncidentalBaseShare times the remesher's own base for the input is incidental (a mesh
// refined once or twice, not a wavelet pyramid): coded as it is, its large base goes
// first whole and its streams run to float precision. The wild corpus's
// refined_elephant.off (2 levels over 5,558 faces; the remesher picks 868) took 237 KB
// so, 70 KB remeshed, and its 70 dB prefix went from 0.85 to about a sixth of Draco's.
constexpr int kIncidentalLevels = 2;
constexpr size_t kIncidentalBaseShare = 4;

bool incidentalStructure(const SemiRegularMesh& sr, const TriMesh& mesh, const RemeshOptions& options) {
  if (sr.levels > kIncidentalLevels) return false;
  const RemeshSize planned = chooseRemeshSize(mesh.positions.size(), mesh.triangles.size(), options);
  return sr.baseFaces.size() > kIncidentalBaseShare * planned.baseFaces;
}

// The input's semi-regular structure, or its remesh when it has none (or is unclean, or
// incidental). Describes the input in `source` either way.
StatusOr<SemiRegularMesh> semiRegularInput(const EncodeCommand& c, const TriMesh& mesh, const ProgressSink& progress,
                                           EncodeSource* source) {
  auto sr = detectSubdivision(mesh, c.maxLevels);
  source->inputVertices = uint32_t(mesh.positions.size());
  source->inputFaces = uint32_t(mesh.triangles.size());
  source->reference = &mesh;
  if (sr.ok() && sr->levels > 0) {
    if (!incidentalStructure(*sr, mesh, c.remesh)) return sr;
    std::printf(
        "%s: subdivision connectivity of %d level%s over a %zu-face base, more than %zu times the remesher's: "
        "taken as irregular\n",
        c.input.c_str(), sr->levels, sr->levels == 1 ? "" : "s", sr->baseFaces.size(), kIncidentalBaseShare);
  }
  RemeshOptions remesh = c.remesh;
  if (c.app->count("--levels")) remesh.levels = c.maxLevels;  // then --levels sizes the remesh
  remesh.progress = progress;
  return remeshForEncode(mesh, c.input, remesh, source);
}

void printReport(const EncodeCommand& c, const SemiRegularMesh& sr, const EncodeReport& report) {
  if (report.exactOnly) {
    std::printf("%s: %llu bytes (%.3f bits per input vertex): header+index %llu, base %llu\n  %s\n", c.output.c_str(),
                (unsigned long long)report.bundleBytes, report.bitsPerInputVertex,
                (unsigned long long)report.headerBytes, (unsigned long long)report.baseBytes, report.exact.c_str());
    return;
  }
  std::printf("%s: %llu bytes (%.3f bits per input vertex): header+index %llu, base %llu, stream %llu of %llu",
              c.output.c_str(), (unsigned long long)report.bundleBytes, report.bitsPerInputVertex,
              (unsigned long long)report.headerBytes, (unsigned long long)report.baseBytes,
              (unsigned long long)report.streamBytes, (unsigned long long)report.fullStreamBytes);
  if (report.exactBytes) std::printf(", exact tail %llu", (unsigned long long)report.exactBytes);
  std::printf("\n");
  std::printf("  %d levels over %u base vertices, %zu base faces; normal share of detail energy %.3f\n", sr.levels,
              sr.baseVertexCount, sr.baseFaces.size(), report.normalShare);
  std::printf("  %u patches (segment %s), %u seams\n", report.patches, c.segmentName.c_str(), report.seams);
  std::printf("  estimated PSNR %.2f dB", report.estimatedPsnr);
  if (report.measuredPsnr > 0) std::printf(", measured %.2f dB", report.measuredPsnr);
  std::printf("\n");
  std::printf("  precision: %s\n", report.precision.c_str());
  std::printf("  %s\n", report.exact.c_str());
  for (const std::string& note : report.notes) std::printf("  note: %s\n", note.c_str());
}

// An input the remesher cannot follow (it fails): an exact-only bundle unless the tail
// is turned off.
std::vector<uint8_t> exactOnly(const TriMesh& mesh, const EncodeOptions& options, const EncodeSource& source,
                               const Status& remeshed, EncodeReport* report) {
  if (options.exact == ExactTail::kNever) orFail(remeshed);
  auto bundle = encodeExactBundle(mesh, options, source, "the remesh failed: " + remeshed.message(), report);
  if (!bundle.ok()) orFail(Status(remeshed.code(), remeshed.message() + "; " + bundle.status().message()));
  return std::move(bundle).value();
}

void runEncode(const EncodeCommand& c) {
  const TriMesh mesh = orFail(readMesh(c.input));
  ProgressBar bar;
  EncodeSource source;
  EncodeOptions options = c.options;
  options.filter = filterOf(c.filterName);
  options.segmentation = segmentationOf(c.segmentName);
  if (c.app->count("--exact")) options.exact = ExactTail::kAlways;
  if (c.noExact) options.exact = ExactTail::kNever;
  // The tail comes by itself below the remesher's own fidelity target (--remesh-psnr).
  options.exactBelowPsnr = c.remesh.targetPsnr;
  options.progress = bar.sink();
  EncodeReport report;
  auto sr = semiRegularInput(c, mesh, bar.sink(), &source);
  const std::vector<uint8_t> bundle = sr.ok() ? orFail(encodeBundle(*sr, options, source, &report), c.input)
                                              : exactOnly(mesh, options, source, sr.status(), &report);
  orFail(writeFile(c.output, bundle));
  printReport(c, sr.ok() ? *sr : SemiRegularMesh{}, report);
}

// --bytes, --bpv or --psnr: at most one.
void addRateOptions(CLI::App* encode, EncodeOptions* o) {
  auto* rate = encode->add_option_group(
      "rate", "Rate target (default: the whole stream; before an exact tail, 5% of the tail), of all before the tail");
  rate->add_option("--bytes", o->targetBytes, "Bundle size in bytes, at most (before an exact tail)");
  rate->add_option("--bpv", o->targetBpv, "Bits per input vertex, whole bundle (before an exact tail)");
  rate->add_option("--psnr", o->targetPsnr, "PSNR in dB against the input (measured, before an exact tail)");
  rate->require_option(0, 1);
}

}  // namespace

Command addEncodeCommand(CLI::App& app) {
  auto c = std::make_shared<EncodeCommand>();
  CLI::App* encode = c->app = app.add_subcommand("encode", "Encode a semi-regular mesh into a bundle (.pwb)");
  encode->add_option("IN", c->input, "Semi-regular mesh (subdivision connectivity, any vertex order)")->required();
  encode->add_option("-o,--output", c->output, "Bundle to write (.pwb)")->required();
  addMaxLevelsOption(encode, &c->maxLevels);
  encode->add_option("--filter", c->filterName, "Prediction filter")->check(CLI::IsMember({"butterfly", "linear"}));
  encode->add_option("--segment", c->segmentName, "Patches: none (one patch, the global chain), rule1 or rule2")
      ->check(CLI::IsMember({"none", "rule1", "rule2"}));
  encode->add_flag("--adaptive", c->options.adaptive,
                   "Per patch, the filter that codes it in fewer bytes; neighbours that chose alike merge");
  addPatchSizeOptions(encode, &c->options.patchSizes);
  addRateOptions(encode, &c->options);
  encode
      ->add_option("--step", c->options.relativeStep,
                   "Quantisation step of level-0 details, fraction of the bbox diagonal (default: follows "
                   "--full-psnr)")
      ->check(CLI::Range(1e-12, 1.0));
  encode
      ->add_option("--full-psnr", c->options.fullPsnr,
                   "PSNR in dB the full stream reaches (default: within 0.5 dB of the remesh's, or the "
                   "input's float32 precision when it is semi-regular already)")
      ->check(CLI::Range(1.0, 400.0));
  encode->add_option("--normal-shift", c->options.normalShift, "Quantise normal details 2^K finer")
      ->check(CLI::Range(0, 16));
  encode
      ->add_option("--base-bits", c->options.basePositionBits,
                   "Draco position bits of the base mesh (default: 12, more where --full-psnr needs them)")
      ->check(CLI::Range(8, 30));
  addRemeshSizeOptions(encode, &c->remesh, "");  // irregular input: --levels sizes the remesh
  auto* exact = encode
                    ->add_option("--exact", c->options.exactBits,
                                 "End with the input itself through Draco at BITS-bit positions (default 14), "
                                 "after every stream; without it, only when the remesh falls short of its target")
                    ->expected(0, 1)
                    ->default_str(std::to_string(EncodeOptions{}.exactBits))
                    ->check(CLI::Range(kMinExactBits, kMaxExactBits));
  encode->add_flag("--no-exact", c->noExact, "No exact tail, even when the remesh falls short of its target")
      ->excludes(exact);
  return {encode, [c] { runEncode(*c); }};
}

}  // namespace patchwave::tools
