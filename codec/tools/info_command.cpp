// `patchwave info FILE [--json]`: a mesh's size, topology and subdivision levels, or a
// bundle's header, index and truncation tables.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "command_util.h"
#include "commands.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/bundle.h"
#include "patchwave/io.h"
#include "patchwave/topology.h"
#include "remesh_command.h"

namespace patchwave::tools {

namespace {

using nlohmann::json;

struct InfoCommand {
  std::string file;
  bool json = false;
};

json meshJson(const std::string& path, const TriMesh& mesh) {
  const TopologyStats s = analyzeTopology(mesh);
  const Box3 box = boundingBox(mesh.positions);
  json j = {{"file", path},
            {"vertices", s.vertices},
            {"faces", s.faces},
            {"edges", s.edges},
            {"boundary_edges", s.boundaryEdges},
            {"boundary_loops", s.boundaryLoops},
            {"components", s.components},
            {"euler_characteristic", s.eulerCharacteristic},
            {"non_manifold_edges", s.nonManifoldEdges},
            {"non_manifold_vertices", s.nonManifoldVertices},
            {"misoriented_edges", s.misorientedEdges},
            {"consistently_oriented", s.consistentlyOriented()},
            {"unreferenced_vertices", s.unreferencedVertices},
            {"degenerate_faces", s.degenerateFaces},
            {"bbox_min", {box.min.x(), box.min.y(), box.min.z()}},
            {"bbox_max", {box.max.x(), box.max.y(), box.max.z()}},
            {"bbox_diagonal", box.diagonal()}};
  j["genus"] = s.manifold() ? json(s.genus) : json(nullptr);
  // Subdivision levels need a clean manifold; say why there are none otherwise.
  auto sr = detectSubdivision(mesh);
  if (sr.ok()) {
    j["subdivision_levels"] = sr->levels;
    j["base_vertices"] = sr->baseVertexCount;
    j["base_faces"] = sr->baseFaces.size();
  } else {
    j["subdivision_levels"] = nullptr;
    j["subdivision_note"] = sr.status().message();
  }
  return j;
}

void printMesh(const json& j) {
  auto yesNo = [](bool b) { return b ? "yes" : "no"; };
  std::printf("%s\n", j["file"].get<std::string>().c_str());
  std::printf("  vertices              %zu\n", j["vertices"].get<size_t>());
  std::printf("  faces                 %zu\n", j["faces"].get<size_t>());
  std::printf("  edges                 %zu\n", j["edges"].get<size_t>());
  std::printf("  boundary loops        %zu (%zu edges)\n", j["boundary_loops"].get<size_t>(),
              j["boundary_edges"].get<size_t>());
  std::printf("  components            %zu\n", j["components"].get<size_t>());
  if (j["genus"].is_null())
    std::printf("  genus                 - (non-manifold)\n");
  else
    std::printf("  genus                 %lld\n", j["genus"].get<long long>());
  std::printf("  euler characteristic  %lld\n", j["euler_characteristic"].get<long long>());
  std::printf("  non-manifold edges    %zu\n", j["non_manifold_edges"].get<size_t>());
  std::printf("  non-manifold vertices %zu\n", j["non_manifold_vertices"].get<size_t>());
  std::printf("  consistently oriented %s (%zu edges disagree)\n", yesNo(j["consistently_oriented"].get<bool>()),
              j["misoriented_edges"].get<size_t>());
  std::printf("  unreferenced vertices %zu\n", j["unreferenced_vertices"].get<size_t>());
  std::printf("  degenerate faces      %zu\n", j["degenerate_faces"].get<size_t>());
  std::printf("  bounding box diagonal %.6g\n", j["bbox_diagonal"].get<double>());
  if (j["subdivision_levels"].is_null())
    std::printf("  subdivision levels    - (%s)\n", j["subdivision_note"].get<std::string>().c_str());
  else
    std::printf("  subdivision levels    %d (base %u vertices, %zu faces)\n", j["subdivision_levels"].get<int>(),
                j["base_vertices"].get<unsigned>(), j["base_faces"].get<size_t>());
}

bool isBundlePath(const std::string& path) { return path.size() >= 4 && path.compare(path.size() - 4, 4, ".pwb") == 0; }

// Index record of stream s (a patch's or a seam's), with its chunk's length and CRC.
json streamJson(const BundleIndex& index, uint32_t s) {
  const StreamRecord& stream = index.stream(s);
  const ChunkRecord& chunk = index.chunks[stream.chunk];
  json points = json::array();
  for (const TruncationRecord& t : stream.truncation)
    points.push_back({{"bytes", t.bytes}, {"rms", t.rmsError}, {"max", t.maxError}});
  return {{"chunk", stream.chunk},
          {"cluster", stream.cluster},
          {"filter", stream.filter == 0 ? "butterfly" : "linear"},
          {"normal_shift", stream.normalShift},
          {"step", stream.step},
          {"complete", bool(stream.flags & kStreamComplete)},
          {"crc32", chunk.crc32},
          {"length", chunk.length},
          {"bbox_min", stream.boxMin},
          {"bbox_max", stream.boxMax},
          {"cone_axis", stream.coneAxis},
          {"cone_cos", stream.coneCos},
          {"truncation", points}};
}

// The exact mesh's record: where it is (the tail, or the base of an exact-only bundle),
// its precision and size, its error against the input.
json exactRecordJson(const BundleIndex& index) {
  const ExactRecord& x = index.exact;
  const double diagonal = index.hasRemesh
                              ? index.remesh.inputDiagonal
                              : std::hypot(index.boxMax[0] - index.boxMin[0], index.boxMax[1] - index.boxMin[1],
                                           index.boxMax[2] - index.boxMin[2]);
  json j = {{"kind", x.kind == ExactKind::kTail ? "tail" : "base"},
            {"position_bits", x.positionBits},
            {"vertices", x.vertices},
            {"faces", x.faces},
            {"rms", x.rms}};
  if (x.rms > 0) j["psnr"] = 20 * std::log10(diagonal / x.rms);
  if (index.exactTail()) j["chunk"] = index.chunks.size() - 1;
  return j;
}

json bundleJson(const std::string& path, const std::vector<uint8_t>& file) {
  const BundleIndex index = orFail(readBundleIndex(file.data(), file.size()), path);
  json chunks = json::array(), patches = json::array();
  const char* kinds[] = {"base", "patch", "seam", "exact"};
  for (const ChunkRecord& c : index.chunks)
    chunks.push_back({{"kind", kinds[int(c.kind)]}, {"offset", c.offset}, {"length", c.length}, {"crc32", c.crc32}});
  // Patch streams first, then seam streams with the two patches each joins.
  json seams = json::array(), order = json::array();
  for (uint32_t s = 0; s < index.streamCount(); ++s) {
    json record = streamJson(index, s);
    if (s < index.patches.size()) {
      patches.push_back(record);
    } else {
      record["patches"] = index.stream(s).patches;
      seams.push_back(record);
    }
  }
  for (const FetchStep& f : index.fetchOrder) order.push_back({f.stream, f.bytes});
  json j = {{"file", path},
            {"version", std::to_string(index.versionMajor) + "." + std::to_string(index.versionMinor)},
            {"file_size", index.fileSize},
            {"input_vertices", index.inputVertices},
            {"input_faces", index.inputFaces},
            {"base_vertices", index.baseVertices},
            {"base_faces", index.baseFaces},
            {"levels", index.levels},
            {"crease_edges", index.creaseEdges},
            {"bbox_min", index.boxMin},
            {"bbox_max", index.boxMax},
            {"remesh_rms", index.remeshRms},
            {"bits_per_input_vertex", 8.0 * double(index.fileSize) / std::max<uint32_t>(index.inputVertices, 1)},
            {"chunks", chunks},
            {"patches", patches},
            {"seams", seams},
            {"fetch_order", order},
            {"extensions", index.extensions.size() + (index.hasRemesh ? 1 : 0)}};
  if (index.hasRemesh) j["remesh"] = remeshRecordJson(index);
  if (index.exact.kind != ExactKind::kAbsent) j["exact"] = exactRecordJson(index);
  return j;
}

void printBundle(const json& j) {
  std::printf("%s: Patchwave bundle %s, %llu bytes (%.3f bits per input vertex)\n",
              j["file"].get<std::string>().c_str(), j["version"].get<std::string>().c_str(),
              j["file_size"].get<unsigned long long>(), j["bits_per_input_vertex"].get<double>());
  std::printf("  input %u vertices, %u faces; base %u vertices, %u faces; %d levels\n",
              j["input_vertices"].get<unsigned>(), j["input_faces"].get<unsigned>(), j["base_vertices"].get<unsigned>(),
              j["base_faces"].get<unsigned>(), j["levels"].get<int>());
  if (!j["crease_edges"].empty())
    std::printf("  %zu base edges along creases (predicted by the curve rule)\n", j["crease_edges"].size());
  if (j.contains("remesh")) printRemeshRecord(j["remesh"]);
  if (j.contains("exact")) {
    const json& x = j["exact"];
    std::printf("  exact mesh (%s): %d-bit Draco of the input, %u vertices, %u faces, RMS %.4g (PSNR %.2f dB)\n",
                x["kind"] == "tail" ? "the tail, after every stream" : "the base: exact only",
                x["position_bits"].get<int>(), x["vertices"].get<unsigned>(), x["faces"].get<unsigned>(),
                x["rms"].get<double>(), x.value("psnr", INFINITY));
  }
  for (const json& c : j["chunks"])
    std::printf("  chunk %-5s offset %10llu length %10llu crc32 %08x\n", c["kind"].get<std::string>().c_str(),
                c["offset"].get<unsigned long long>(), c["length"].get<unsigned long long>(),
                c["crc32"].get<unsigned>());
  std::printf("  %zu patches, %zu seams, %zu fetch steps, %zu extension sections\n", j["patches"].size(),
              j["seams"].size(), j["fetch_order"].size(), j["extensions"].get<size_t>());
  int n = 0;
  for (const json& stream : j["patches"]) {
    std::printf("  patch %d: cluster %d, %s filter, step %.4g, normal shift %d, %s stream of %llu bytes\n", n++,
                stream["cluster"].get<int>(), stream["filter"].get<std::string>().c_str(), stream["step"].get<double>(),
                stream["normal_shift"].get<int>(), stream["complete"].get<bool>() ? "whole" : "cut",
                stream["length"].get<unsigned long long>());
    if (j["patches"].size() > 8) continue;  // tables of a few patches only
    std::printf("    %10s  %12s\n", "bytes", "est. rms");
    for (const json& t : stream["truncation"])
      std::printf("    %10u  %12.4e\n", t["bytes"].get<unsigned>(), t["rms"].get<double>());
  }
  n = 0;
  for (const json& stream : j["seams"])
    std::printf("  seam %d: patches %u and %u, %llu bytes\n", n++, stream["patches"][0].get<unsigned>(),
                stream["patches"][1].get<unsigned>(), stream["length"].get<unsigned long long>());
}

void runInfo(const InfoCommand& c) {
  if (isBundlePath(c.file)) {
    const json j = bundleJson(c.file, orFail(readFile(c.file)));
    if (c.json)
      printJson(j);
    else
      printBundle(j);
  } else {
    const json j = meshJson(c.file, orFail(readMesh(c.file)));
    if (c.json)
      printJson(j);
    else
      printMesh(j);
  }
}

}  // namespace

Command addInfoCommand(CLI::App& app) {
  auto c = std::make_shared<InfoCommand>();
  CLI::App* info = app.add_subcommand("info", "Print a mesh's size, topology and subdivision levels");
  info->add_option("FILE", c->file, "Mesh file (OBJ, PLY, OFF, STL, glTF/GLB, or .gz of one) or bundle (.pwb)")
      ->required();
  info->add_flag("--json", c->json, "Print JSON");
  return {info, [c] { runInfo(*c); }};
}

}  // namespace patchwave::tools
