// `patchwave remesh IN -o OUT.ply`, and the remeshing `encode` applies to irregular input
// (its report, and the record a bundle keeps of it).
#include "remesh_command.h"

#include <chrono>
#include <cstdio>
#include <iterator>
#include <memory>

#include <nlohmann/json.hpp>

#include "command_util.h"
#include "commands.h"
#include "patchwave/io.h"
#include "progress_bar.h"

namespace patchwave::tools {

namespace {

struct RemeshCommand {
  std::string input, output;
  RemeshOptions options;
  bool json = false;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void printReport(const std::string& path, const RemeshReport& r, size_t srVertices, size_t srFaces, double seconds) {
  for (const std::string& note : r.clean.notes) std::printf("  repaired: %s\n", note.c_str());
  std::printf("  input %zu vertices, %zu faces -> %zu vertices, %zu faces (%.2f x input vertices)\n", r.inputVertices,
              r.inputFaces, srVertices, srFaces, double(srVertices) / double(r.inputVertices));
  std::printf("  base %zu vertices, %zu faces (asked %zu), %d levels\n", r.baseVertices, r.baseFaces, r.targetBaseFaces,
              r.levels);
  if (r.tries.size() > 1)
    for (const RemeshTry& t : r.tries)
      std::printf("  sizing try: %.2f x input vertices, %zu base faces, %d levels, %zu vertices: %.2f dB\n",
                  t.vertexRatio, t.baseFaces, t.levels, t.vertices, t.psnr);
  if (!r.sizing.empty()) std::printf("  sizing: %s\n", r.sizing.c_str());
  const size_t placed =
      r.pierced + r.closestPoint + r.relaxed + r.smoothed + r.midpoint + r.boundaryCurve + r.creaseCurve + r.parametric;
  std::printf(
      "  odd vertices: %zu pierced along the normal (%.1f%%), %zu closest point, %zu relaxed, "
      "%zu smoothed, %zu midpoint, %zu on boundary curves, %zu on creases, %zu parametric\n",
      r.pierced, placed ? 100.0 * double(r.pierced) / double(placed) : 0.0, r.closestPoint, r.relaxed, r.smoothed,
      r.midpoint, r.boundaryCurve, r.creaseCurve, r.parametric);
  if (r.fitMoved + r.fitReverted > 0)
    std::printf(
        "  least-squares fit: %zu vertices moved along their normals, %zu moves taken back (a face would turn)\n",
        r.fitMoved, r.fitReverted);
  if (r.creaseChains > 0)
    std::printf("  creases: %zu chains over %zu input vertices, %zu base edges\n", r.creaseChains, r.creaseVertices,
                r.baseCreaseEdges);
  std::printf("  remeshing error vs %s: RMS %.6g, Hausdorff %.6g (diagonal %.6g), PSNR %.2f dB\n", path.c_str(),
              r.distance.rms, r.distance.hausdorff, r.distance.diagonal, r.distance.psnr);
  std::printf("  normal share of detail energy (Butterfly, decoder frames): %.2f%%\n",
              100.0 * r.details.overall.normalShare());
  std::printf(
      "  minimum angle %.2f deg, %.3f%% of faces with an angle below 5 deg; flipped faces: %zu vs parent, "
      "%zu vs input\n",
      r.minAngleDegrees, 100.0 * r.sliverShare, r.flippedVsParent, r.flippedVsInput);
  const TopologyStats& a = r.inputTopology;
  const TopologyStats& b = r.outputTopology;
  std::printf("  topology: genus %lld -> %lld, boundary loops %zu -> %zu, components %zu -> %zu, manifold %s: %s\n",
              a.genus, b.genus, a.boundaryLoops, b.boundaryLoops, a.components, b.components,
              b.manifold() ? "yes" : "no", r.topologyPreserved ? "preserved" : "NOT PRESERVED");
  std::printf("  time %.2f s (clean %.2f, base %.2f, resample %.2f, measure %.2f)\n", seconds, r.cleanSeconds,
              r.decimateSeconds, r.resampleSeconds, r.measureSeconds);
}

nlohmann::json triesJson(const RemeshReport& r) {
  nlohmann::json tries = nlohmann::json::array();
  for (const RemeshTry& t : r.tries)
    tries.push_back({{"vertex_ratio", t.vertexRatio},
                     {"base_faces", t.baseFaces},
                     {"levels", t.levels},
                     {"vertices", t.vertices},
                     {"psnr", t.psnr}});
  return tries;
}

nlohmann::json reportJson(const RemeshReport& r, size_t srVertices, size_t srFaces, double seconds) {
  return {{"input_vertices", r.inputVertices},
          {"input_faces", r.inputFaces},
          {"vertices", srVertices},
          {"faces", srFaces},
          {"levels", r.levels},
          {"base_vertices", r.baseVertices},
          {"base_faces", r.baseFaces},
          {"pierced", r.pierced},
          {"closest_point", r.closestPoint},
          {"relaxed", r.relaxed},
          {"smoothed", r.smoothed},
          {"midpoint", r.midpoint},
          {"boundary_curve", r.boundaryCurve},
          {"crease_curve", r.creaseCurve},
          {"parametric", r.parametric},
          {"fit_moved", r.fitMoved},
          {"fit_reverted", r.fitReverted},
          {"crease_chains", r.creaseChains},
          {"base_crease_edges", r.baseCreaseEdges},
          {"rms", r.distance.rms},
          {"hausdorff", r.distance.hausdorff},
          {"diagonal", r.distance.diagonal},
          {"psnr", r.distance.psnr},
          {"normal_share", r.details.overall.normalShare()},
          {"min_angle_degrees", r.minAngleDegrees},
          {"sliver_share", r.sliverShare},
          {"flipped_vs_parent", r.flippedVsParent},
          {"flipped_vs_input", r.flippedVsInput},
          {"genus_in", r.inputTopology.genus},
          {"genus_out", r.outputTopology.genus},
          {"boundary_loops_in", r.inputTopology.boundaryLoops},
          {"boundary_loops_out", r.outputTopology.boundaryLoops},
          {"topology_preserved", r.topologyPreserved},
          {"repairs", r.clean.notes},
          {"sizing", r.sizing},
          {"sizing_tries", triesJson(r)},
          {"seconds", seconds}};
}

// Remeshes, writes, prints the report.
Status runRemesh(const RemeshCommand& c) {
  const auto t0 = std::chrono::steady_clock::now();
  auto mesh = readMesh(c.input);
  if (!mesh.ok()) return mesh.status();
  RemeshReport report;
  ProgressBar bar;
  RemeshOptions options = c.options;
  options.progress = bar.sink();
  auto sr = remesh(*mesh, options, &report);
  if (!sr.ok()) return Status(sr.status().code(), c.input + ": " + sr.status().message());
  auto tri = toTriMesh(*sr);
  if (!tri.ok()) return tri.status();
  PW_RETURN_IF_ERROR(writeMesh(c.output, *tri));
  const double seconds = secondsSince(t0);
  if (c.json) {
    nlohmann::json j = reportJson(report, tri->positions.size(), tri->triangles.size(), seconds);
    j["input"] = c.input;
    j["output"] = c.output;
    printJson(j);
  } else {
    std::printf("%s: remeshed %s\n", c.output.c_str(), c.input.c_str());
    printReport(c.input, report, tri->positions.size(), tri->triangles.size(), seconds);
  }
  return Status::Ok();
}

}  // namespace

void addRemeshSizeOptions(CLI::App* app, RemeshOptions* o, const std::string& levelsName) {
  if (!levelsName.empty())
    app->add_option(levelsName, o->levels, "Quadrisection levels of the remesh (default: from the target)")
        ->check(CLI::Range(1, 8));
  app->add_option("--base-faces", o->baseFaces, "Faces of the remesh's base mesh (default: from the target)")
      ->check(CLI::Range(size_t(1), size_t(1) << 26));
  app->add_option("--max-vertices", o->maxVertices, "At most this many remesh vertices");
  app->add_option("--vertex-ratio", o->vertexRatio, "Remesh vertices per input vertex of the first try (default 2.5)")
      ->check(CLI::Range(0.1, 64.0));
  app->add_option("--remesh-psnr", o->targetPsnr,
                  "Remesh again with more vertices while its PSNR against the input is below this (default 80 dB; "
                  "0: one try)")
      ->check(CLI::Range(0.0, 200.0));
  app->add_option("--crease-angle", o->creaseAngleDegrees,
                  "Edges whose faces meet at more than this dihedral angle are kept as creases (default 40; 0: none)")
      ->check(CLI::Range(0.0, 180.0));
  app->add_flag("!--no-parametrization", o->parametrize,
                "Pierce without the parametrization built while decimating (for comparisons)");
  app->add_flag("!--no-fit", o->fit,
                "Keep every vertex on the input, without the last least-squares fit along the normals (for "
                "comparisons)");
  app->add_option("--base-error-bound", o->baseErrorBound,
                  "Experimental, for coarse bases: decimate by bounded error from this share of the diagonal "
                  "(e.g. 5e-4; 0: quadric order, the default)")
      ->check(CLI::Range(0.0, 1.0));
  app->add_option("--max-vertex-ratio", o->maxVertexRatio,
                  "At most this many remesh vertices per input vertex when sizing by PSNR (default 8)")
      ->check(CLI::Range(0.1, 64.0));
}

Command addRemeshCommand(CLI::App& app) {
  auto c = std::make_shared<RemeshCommand>();
  CLI::App* remesh = app.add_subcommand("remesh", "Remesh any triangle mesh to a semi-regular one");
  remesh->add_option("IN", c->input, "Input mesh")->required();
  remesh
      ->add_option("-o,--output", c->output,
                   "Semi-regular mesh to write (base vertices first, "
                   "faces in hierarchical order)")
      ->required();
  addRemeshSizeOptions(remesh, &c->options);
  remesh->add_flag("--json", c->json, "Print the report as JSON");
  return {remesh, [c] { orFail(runRemesh(*c)); }};
}

nlohmann::json remeshRecordJson(const BundleIndex& index) {
  const RemeshRecord& m = index.remesh;
  std::vector<std::string> repairs;
  const char* names[] = {"welded",     "degenerate",         "duplicate_faces", "tiny_components", "unreferenced",
                         "reoriented", "non_manifold_edges", "split_vertices",  "orientation_cuts"};
  for (int b = 0; b < int(std::size(names)); ++b)
    if (m.repairs & (1u << b)) repairs.push_back(names[b]);
  return {{"psnr", m.psnr},
          {"rms", index.remeshRms},
          {"hausdorff", index.remeshHausdorff},
          {"input_diagonal", m.inputDiagonal},
          {"normal_share", m.normalShare},
          {"min_angle_degrees", m.minAngleDegrees},
          {"flipped_faces", m.flippedFaces},
          {"vertices", m.targetVertices},
          {"repairs", repairs}};
}

void printRemeshRecord(const nlohmann::json& j) {
  std::string repairs;
  for (const auto& r : j["repairs"]) repairs += (repairs.empty() ? "" : ", ") + r.get<std::string>();
  std::printf(
      "  remeshed from the input: %u vertices, PSNR %.2f dB (RMS %.4g, Hausdorff %.4g), normal share %.2f%%, "
      "min angle %.2f deg, %u flipped faces%s%s\n",
      j["vertices"].get<unsigned>(), j["psnr"].get<double>(), j["rms"].get<double>(), j["hausdorff"].get<double>(),
      100.0 * j["normal_share"].get<double>(), j["min_angle_degrees"].get<double>(), j["flipped_faces"].get<unsigned>(),
      repairs.empty() ? "" : "; repaired: ", repairs.c_str());
}

StatusOr<SemiRegularMesh> remeshForEncode(const TriMesh& mesh, const std::string& path, const RemeshOptions& options,
                                          EncodeSource* source) {
  const auto t0 = std::chrono::steady_clock::now();
  RemeshReport report;
  auto sr = remesh(mesh, options, &report);
  if (!sr.ok()) return Status(sr.status().code(), path + ": " + sr.status().message());
  std::printf("%s: irregular, remeshed first\n", path.c_str());
  printReport(path, report, sr->positions.size(), size_t(sr->baseFaces.size()) << (2 * sr->levels), secondsSince(t0));
  source->inputVertices = uint32_t(mesh.positions.size());
  source->inputFaces = uint32_t(mesh.triangles.size());
  source->remeshRms = report.distance.rms;
  source->remeshHausdorff = report.distance.hausdorff;
  source->hasRemesh = true;
  RemeshRecord& m = source->remesh;
  m.psnr = report.distance.psnr;
  m.inputDiagonal = report.distance.diagonal;
  m.normalShare = float(report.details.overall.normalShare());
  m.minAngleDegrees = float(report.minAngleDegrees);
  m.flippedFaces = uint32_t(report.flippedVsInput);
  const CleanReport& c = report.clean;
  m.repairs = (c.weldedVertices ? kRepairWelded : 0) | (c.degenerateFaces ? kRepairDegenerate : 0) |
              (c.duplicateFaces ? kRepairDuplicateFaces : 0) | (c.droppedComponents ? kRepairTinyComponents : 0) |
              (c.unreferencedVertices ? kRepairUnreferenced : 0) | (c.reorientedFaces ? kRepairReoriented : 0) |
              (c.nonManifoldEdges ? kRepairNonManifoldEdges : 0) | (c.splitVertices ? kRepairSplitVertices : 0) |
              (c.orientationCuts ? kRepairOrientationCuts : 0);
  m.targetVertices = uint32_t(sr->positions.size());
  return sr;
}

}  // namespace patchwave::tools
