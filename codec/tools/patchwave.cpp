// patchwave: the command-line tool. One subcommand per job; every failure prints one line
// "patchwave: error: ..." and exits non-zero.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "patchwave/bundle.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/io.h"
#include "patchwave/metric.h"
#include "patchwave/segment.h"
#include "patchwave/semi_regular.h"
#include "patchwave/topology.h"
#include "remesh_command.h"

namespace pw = patchwave;
using nlohmann::json;

namespace {

struct Failure {
  std::string message;
};

// The value, or a Failure with the message (prefixed by `context`, e.g. the file name).
template <class T>
T orFail(pw::StatusOr<T> result, const std::string& context = "") {
  if (!result.ok()) throw Failure{context.empty() ? result.status().message() : context + ": " + result.status().message()};
  return std::move(result).value();
}
void orFail(const pw::Status& status, const std::string& context = "") {
  if (!status.ok()) throw Failure{context.empty() ? status.message() : context + ": " + status.message()};
}

json infoJson(const std::string& path, const pw::TriMesh& mesh) {
  const pw::TopologyStats s = pw::analyzeTopology(mesh);
  const pw::Box3 box = pw::boundingBox(mesh.positions);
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
  auto sr = pw::detectSubdivision(mesh);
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

void printInfo(const json& j) {
  auto yesNo = [](bool b) { return b ? "yes" : "no"; };
  std::printf("%s\n", j["file"].get<std::string>().c_str());
  std::printf("  vertices              %zu\n", j["vertices"].get<size_t>());
  std::printf("  faces                 %zu\n", j["faces"].get<size_t>());
  std::printf("  edges                 %zu\n", j["edges"].get<size_t>());
  std::printf("  boundary loops        %zu (%zu edges)\n", j["boundary_loops"].get<size_t>(),
              j["boundary_edges"].get<size_t>());
  std::printf("  components            %zu\n", j["components"].get<size_t>());
  if (j["genus"].is_null()) std::printf("  genus                 - (non-manifold)\n");
  else std::printf("  genus                 %lld\n", j["genus"].get<long long>());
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

json distanceJson(const pw::SurfaceDistance& d) {
  auto side = [](const pw::OneSidedDistance& s) {
    return json{{"rms", s.rms}, {"mean", s.mean}, {"hausdorff", s.hausdorff}, {"samples", s.samples}};
  };
  return {{"rms", d.rms},           {"hausdorff", d.hausdorff},          {"diagonal", d.diagonal},
          {"psnr", std::isfinite(d.psnr) ? json(d.psnr) : json("inf")},   {"forward", side(d.forward)},
          {"backward", side(d.backward)}};
}

void printDistance(const pw::SurfaceDistance& d) {
  std::printf("  A->B  rms %.6e  mean %.6e  hausdorff %.6e  (%zu samples)\n", d.forward.rms, d.forward.mean,
              d.forward.hausdorff, d.forward.samples);
  std::printf("  B->A  rms %.6e  mean %.6e  hausdorff %.6e  (%zu samples)\n", d.backward.rms, d.backward.mean,
              d.backward.hausdorff, d.backward.samples);
  std::printf("  symmetric rms %.6e (%.3g of diagonal %.6g), hausdorff %.6e\n", d.rms,
              d.diagonal > 0 ? d.rms / d.diagonal : 0.0, d.diagonal, d.hausdorff);
  std::printf("  PSNR %.2f dB\n", d.psnr);
}

// The semi-regular structure of a mesh, or a Failure saying why it has none.
pw::SemiRegularMesh semiRegularOrFail(const pw::TriMesh& mesh, const std::string& path, int maxLevels,
                                      const std::string& why) {
  auto sr = pw::detectSubdivision(mesh, maxLevels);
  if (!sr.ok()) throw Failure{path + ": " + sr.status().message()};
  if (sr->levels == 0)
    throw Failure{path + ": no subdivision connectivity found (not a semi-regular mesh); " + why};
  return std::move(sr).value();
}

// --min-patch-faces and --max-patch-faces, for encode and segment.
void addPatchSizeOptions(CLI::App* command, pw::PatchSizes* sizes) {
  command->add_option("--min-patch-faces", sizes->minFaces,
                      "Merge patches of fewer base faces into a neighbour (-1: base faces / 64; 0: none)")
      ->check(CLI::Range(-1, 1 << 30));
  command->add_option("--max-patch-faces", sizes->maxFaces,
                      "Cut patches of more base faces into compact pieces (0: none, default; -1: max(16, base faces / 8))")
      ->check(CLI::Range(-1, 1 << 30));
}

// The paper's Table 1 for one mesh, both rules, then what each rule segmented on.
void printSegmentTable(const std::string& name, const pw::Partition* byRule[2]) {
  const pw::SegmentStatistics& a = byRule[0]->stats;
  const pw::SegmentStatistics& b = byRule[1]->stats;
  std::printf("  %-24s %8s %8s %9s %8s %9s %8s\n", "", "# vtx", "# face", "# reg. 1", "% rough", "# reg. 2",
              "% rough");
  std::printf("  %-24s %8zu %8zu %9zu %7.1f%% %9zu %7.1f%%\n", name.c_str(), a.vertices, a.faces, a.regions,
              100 * a.roughShare, b.regions, 100 * b.roughShare);
  for (int r = 0; r < 2; ++r) {
    const pw::SegmentStatistics& s = byRule[r]->stats;
    std::printf("  rule %d: classified on level %d: %zu regions, %.1f%% rough faces there; %zu small patches merged, "
                "%zu pieces cut from large ones\n",
                r + 1, s.supportLevel, s.supportRegions, 100 * s.supportRoughShare, s.mergedRegions, s.splitRegions);
  }
}

bool isBundlePath(const std::string& path) {
  return path.size() >= 4 && path.compare(path.size() - 4, 4, ".pwb") == 0;
}

json bundleJson(const std::string& path, const std::vector<uint8_t>& file) {
  const pw::BundleIndex index = orFail(pw::readBundleIndex(file.data(), file.size()), path);
  json chunks = json::array(), patches = json::array();
  const char* kinds[] = {"base", "patch", "seam"};
  for (const pw::ChunkRecord& c : index.chunks)
    chunks.push_back({{"kind", kinds[int(c.kind)]}, {"offset", c.offset}, {"length", c.length}, {"crc32", c.crc32}});
  json seams = json::array(), order = json::array();
  for (uint32_t s = 0; s < index.streamCount(); ++s) {
    const pw::StreamRecord& p = index.stream(s);
    json points = json::array();
    for (const pw::TruncationRecord& t : p.truncation) points.push_back({{"bytes", t.bytes}, {"rms", t.rmsError}});
    json record = {{"chunk", p.chunk}, {"cluster", p.cluster}, {"filter", p.filter == 0 ? "butterfly" : "linear"},
                   {"normal_shift", p.normalShift}, {"step", p.step},
                   {"complete", bool(p.flags & pw::kStreamComplete)}, {"crc32", index.chunks[p.chunk].crc32},
                   {"length", index.chunks[p.chunk].length}, {"bbox_min", p.boxMin}, {"bbox_max", p.boxMax},
                   {"cone_axis", p.coneAxis}, {"cone_cos", p.coneCos}, {"truncation", points}};
    if (s < index.patches.size()) {
      patches.push_back(record);
    } else {
      record["patches"] = p.patches;
      seams.push_back(record);
    }
  }
  for (const pw::FetchStep& f : index.fetchOrder) order.push_back({f.stream, f.bytes});
  json j = {{"file", path},
          {"version", std::to_string(index.versionMajor) + "." + std::to_string(index.versionMinor)},
          {"file_size", index.fileSize},
          {"input_vertices", index.inputVertices},
          {"input_faces", index.inputFaces},
          {"base_vertices", index.baseVertices},
          {"base_faces", index.baseFaces},
          {"levels", index.levels},
          {"bbox_min", index.boxMin},
          {"bbox_max", index.boxMax},
          {"remesh_rms", index.remeshRms},
          {"bits_per_input_vertex", 8.0 * double(index.fileSize) / std::max<uint32_t>(index.inputVertices, 1)},
          {"chunks", chunks},
          {"patches", patches},
          {"seams", seams},
          {"fetch_order", order},
          {"extensions", index.extensions.size() + (index.hasRemesh ? 1 : 0)}};
  if (index.hasRemesh) j["remesh"] = pw::tools::remeshRecordJson(index);
  return j;
}

void printBundle(const json& j) {
  std::printf("%s: Patchwave bundle %s, %llu bytes (%.3f bits per input vertex)\n", j["file"].get<std::string>().c_str(),
              j["version"].get<std::string>().c_str(), j["file_size"].get<unsigned long long>(),
              j["bits_per_input_vertex"].get<double>());
  std::printf("  input %u vertices, %u faces; base %u vertices, %u faces; %d levels\n",
              j["input_vertices"].get<unsigned>(), j["input_faces"].get<unsigned>(), j["base_vertices"].get<unsigned>(),
              j["base_faces"].get<unsigned>(), j["levels"].get<int>());
  if (j.contains("remesh")) pw::tools::printRemeshRecord(j["remesh"]);
  for (const json& c : j["chunks"])
    std::printf("  chunk %-5s offset %10llu length %10llu crc32 %08x\n", c["kind"].get<std::string>().c_str(),
                c["offset"].get<unsigned long long>(), c["length"].get<unsigned long long>(), c["crc32"].get<unsigned>());
  std::printf("  %zu patches, %zu seams, %zu fetch steps, %zu extension sections\n", j["patches"].size(),
              j["seams"].size(), j["fetch_order"].size(), j["extensions"].get<size_t>());
  int n = 0;
  for (const json& p : j["patches"]) {
    std::printf("  patch %d: cluster %d, %s filter, step %.4g, normal shift %d, %s stream of %llu bytes\n", n++,
                p["cluster"].get<int>(), p["filter"].get<std::string>().c_str(), p["step"].get<double>(),
                p["normal_shift"].get<int>(), p["complete"].get<bool>() ? "whole" : "cut",
                p["length"].get<unsigned long long>());
    if (j["patches"].size() > 8) continue;  // tables of a few patches only
    std::printf("    %10s  %12s\n", "bytes", "est. rms");
    for (const json& t : p["truncation"])
      std::printf("    %10u  %12.4e\n", t["bytes"].get<unsigned>(), t["rms"].get<double>());
  }
  n = 0;
  for (const json& p : j["seams"])
    std::printf("  seam %d: patches %u and %u, %llu bytes\n", n++, p["patches"][0].get<unsigned>(),
                p["patches"][1].get<unsigned>(), p["length"].get<unsigned long long>());
}

// --segment none|rule1|rule2
pw::Segmentation segmentationOf(const std::string& name) {
  return name == "none" ? pw::Segmentation::kNone : name == "rule2" ? pw::Segmentation::kRule2 : pw::Segmentation::kRule1;
}

// --roi P[,P...] and --others base|subdiv|BYTES into a selective decoding request.
pw::SelectiveDecode selectiveRequest(uint64_t bytes, int depth, const std::string& roi, const std::string& others) {
  pw::SelectiveDecode r;
  if (bytes) r.bytes = bytes;
  r.depth = depth;
  size_t at = 0;
  while (at < roi.size()) {
    const size_t comma = roi.find(',', at);
    const std::string item = roi.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (item.empty() || item.find_first_not_of("0123456789") != std::string::npos)
      throw Failure{"--roi: '" + item + "' is not a patch number"};
    r.roi.push_back(uint32_t(std::stoul(item)));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  if (others == "base") {
    r.others = pw::OthersMode::kBase;
  } else if (others == "subdiv") {
    r.others = pw::OthersMode::kSubdivision;
  } else if (!others.empty() && others.find_first_not_of("0123456789") == std::string::npos) {
    r.others = pw::OthersMode::kBytes;
    r.othersBytes = std::stoull(others);
  } else {
    throw Failure{"--others: '" + others + "' is not base, subdiv or a byte count"};
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Patchwave: progressive, patch-based wavelet compression of triangle meshes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "patchwave 0.1.0");

  std::string input, output, other;
  bool asJson = false;

  auto* info = app.add_subcommand("info", "Print a mesh's size, topology and subdivision levels");
  info->add_option("FILE", input, "Mesh file (OBJ, PLY, OFF, STL, glTF/GLB, or .gz of one) or bundle (.pwb)")
      ->required();
  info->add_flag("--json", asJson, "Print JSON");

  pw::MetricOptions metricOptions;
  auto* metric = app.add_subcommand("metric", "Surface distance of B from reference A (RMS, Hausdorff, PSNR)");
  metric->add_option("A", input, "Reference mesh")->required();
  metric->add_option("B", other, "Compared mesh")->required();
  metric->add_option("--samples", metricOptions.samples, "Area samples per surface (default 10 x max faces)");
  metric->add_option("--step", metricOptions.step, "Sample spacing as a fraction of A's bbox diagonal");
  metric->add_option("--threads", metricOptions.threads, "Worker threads (default: all cores)");
  metric->add_flag("--json", asJson, "Print JSON");
  std::vector<double> region;
  metric->add_option("--region", region, "Measure only inside the box xmin,ymin,zmin,xmax,ymax,zmax")
      ->delimiter(',')
      ->expected(6);

  int levels = 1;
  auto* subdivide = app.add_subcommand("subdivide", "Split every face 1-to-4, odd vertices at edge midpoints");
  subdivide->add_option("IN", input, "Input mesh")->required();
  subdivide->add_option("-o,--output", output, "Output mesh (PLY, OBJ, GLB)")->required();
  subdivide->add_option("--levels", levels, "Number of 1-to-4 splits")->check(CLI::Range(0, 10));
  bool ascii = false;
  subdivide->add_flag("--ascii", ascii, "Write ASCII PLY");

  auto* convert = app.add_subcommand("convert", "Convert a mesh between formats");
  convert->add_option("IN", input, "Input mesh")->required();
  convert->add_option("-o,--output", output, "Output mesh (PLY, OBJ, GLB)")->required();
  convert->add_flag("--ascii", ascii, "Write ASCII PLY");

  double amplitude = 1e-3;
  uint32_t seed = 1;
  auto* noise = app.add_subcommand("noise", "Displace vertices along their normals by uniform noise");
  noise->add_option("IN", input, "Input mesh")->required();
  noise->add_option("-o,--output", output, "Output mesh")->required();
  noise->add_option("--amplitude", amplitude, "Largest displacement, as a fraction of the bbox diagonal")
      ->check(CLI::Range(0.0, 1.0));
  noise->add_option("--seed", seed, "Random seed");

  pw::EncodeOptions encodeOptions;
  std::string filterName = "butterfly";
  int maxLevels = 12;
  uint64_t targetBytes = 0;
  auto* encode = app.add_subcommand("encode", "Encode a semi-regular mesh into a bundle (.pwb)");
  encode->add_option("IN", input, "Semi-regular mesh (subdivision connectivity, any vertex order)")->required();
  encode->add_option("-o,--output", output, "Bundle to write (.pwb)")->required();
  encode->add_option("--levels", maxLevels, "Use at most this many subdivision levels")->check(CLI::Range(1, 12));
  encode->add_option("--filter", filterName, "Prediction filter")->check(CLI::IsMember({"butterfly", "linear"}));
  std::string segmentName = "rule1";
  encode->add_option("--segment", segmentName, "Patches: none (one patch, the global chain), rule1 or rule2")
      ->check(CLI::IsMember({"none", "rule1", "rule2"}));
  encode->add_flag("--adaptive", encodeOptions.adaptive, "Per patch, the filter that codes it in fewer bytes; neighbours that chose alike merge");
  addPatchSizeOptions(encode, &encodeOptions.patchSizes);
  auto* rate = encode->add_option_group("rate", "Rate target (default: the whole stream)");
  rate->add_option("--bytes", encodeOptions.targetBytes, "Bundle size in bytes, at most");
  rate->add_option("--bpv", encodeOptions.targetBpv, "Bits per input vertex, whole bundle");
  rate->add_option("--psnr", encodeOptions.targetPsnr, "PSNR in dB against the input (measured)");
  rate->require_option(0, 1);
  encode->add_option("--step", encodeOptions.relativeStep, "Finest quantisation step, fraction of the bbox diagonal")
      ->check(CLI::Range(1e-9, 1.0));
  encode->add_option("--normal-shift", encodeOptions.normalShift, "Quantise normal details 2^K finer")
      ->check(CLI::Range(0, 16));
  encode->add_option("--base-bits", encodeOptions.basePositionBits, "Draco position bits of the base mesh")
      ->check(CLI::Range(8, 30));

  pw::RemeshOptions encodeRemesh;
  pw::tools::addRemeshSizeOptions(encode, &encodeRemesh, "");  // irregular input: --levels sizes the remesh
  pw::tools::RemeshCommand* remeshCmd = pw::tools::addRemeshCommand(app);

  int rule = 1;
  pw::SegmentOptions segmentOptions;
  auto* segmentCmd = app.add_subcommand("segment", "Segment a semi-regular mesh into patches by wavelet roughness");
  segmentCmd->add_option("IN", input, "Semi-regular mesh (subdivision connectivity, any vertex order)")->required();
  segmentCmd->add_option("-o,--output", output, "PLY to write: the finest mesh, faces coloured by patch")->required();
  segmentCmd->add_option("--rule", rule, "Patches written: rule 1 (first resolution level, projected to the base) "
                                         "or 2 (base level); the table shows both")
      ->check(CLI::IsMember({1, 2}));
  segmentCmd->add_option("--clusters", segmentOptions.clusters, "K-means clusters (smooth to rough)")
      ->check(CLI::Range(1, 16));
  segmentCmd->add_option("--filter", filterName, "Prediction filter of the analysis")
      ->check(CLI::IsMember({"butterfly", "linear"}));
  segmentCmd->add_option("--levels", maxLevels, "Use at most this many subdivision levels")->check(CLI::Range(1, 12));
  addPatchSizeOptions(segmentCmd, &segmentOptions.sizes);
  segmentCmd->add_flag("--polar-angle", segmentOptions.polarAngle,
                       "Classify by the details' angle with the normal too");

  int depth = -1;
  auto* decode = app.add_subcommand("decode", "Decode a bundle, or a prefix of it, to a mesh");
  decode->add_option("IN", input, "Bundle (.pwb)")->required();
  decode->add_option("-o,--output", output, "Mesh to write (PLY, OBJ, GLB)")->required();
  decode->add_option("--bytes", targetBytes, "Spend N bytes (header, index, base and streams) in the encoder's "
                                             "rate-distortion order");
  uint64_t prefixBytes = 0;
  decode->add_option("--prefix", prefixBytes, "Decode only the first N bytes of the file (an interrupted download)");
  std::string roi, others = "base";
  decode->add_option("--roi", roi, "Region of interest: patches P[,P...] (their streams and seams)");
  decode->add_option("--others", others, "Patches outside the ROI: base, subdiv (no details) or BYTES of their streams");
  decode->add_option("--depth", depth, "Subdivision depth to synthesise (default: all levels)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "patchwave: error: %s (see patchwave --help)\n", e.what());
    return 2;
  }

  try {
    if (*info && isBundlePath(input)) {
      const json j = bundleJson(input, orFail(pw::readFile(input)));
      if (asJson) std::cout << j.dump(2) << "\n";
      else printBundle(j);
    } else if (*info) {
      const json j = infoJson(input, orFail(pw::readMesh(input)));
      if (asJson) std::cout << j.dump(2) << "\n";
      else printInfo(j);
    } else if (*metric) {
      const pw::TriMesh a = orFail(pw::readMesh(input));
      const pw::TriMesh b = orFail(pw::readMesh(other));
      if (region.size() == 6) {
        metricOptions.hasRegion = true;
        metricOptions.region.min = pw::Vec3(region[0], region[1], region[2]);
        metricOptions.region.max = pw::Vec3(region[3], region[4], region[5]);
      }
      const pw::SurfaceDistance d = orFail(pw::surfaceDistance(a, b, metricOptions));
      if (asJson) {
        json j = distanceJson(d);
        j["a"] = input;
        j["b"] = other;
        std::cout << j.dump(2) << "\n";
      } else {
        std::printf("%s -> %s\n", input.c_str(), other.c_str());
        printDistance(d);
      }
    } else if (*subdivide) {
      const pw::TriMesh m = orFail(pw::readMesh(input));
      const pw::Hierarchy h = orFail(pw::Hierarchy::build(uint32_t(m.positions.size()), m.triangles, levels), input);
      pw::TriMesh out;
      out.positions = pw::midpointPositions(h, m.positions);
      out.triangles = h.faces(levels);
      pw::WriteOptions options;
      options.binary = !ascii;
      orFail(pw::writeMesh(output, out, options));
      std::printf("%s: %zu vertices, %zu faces (%d levels over %zu faces)\n", output.c_str(),
                  out.positions.size(), out.triangles.size(), levels, m.triangles.size());
    } else if (*convert) {
      const pw::TriMesh m = orFail(pw::readMesh(input));
      pw::WriteOptions options;
      options.binary = !ascii;
      orFail(pw::writeMesh(output, m, options));
      std::printf("%s: %zu vertices, %zu faces\n", output.c_str(), m.positions.size(), m.triangles.size());
    } else if (*noise) {
      pw::TriMesh m = orFail(pw::readMesh(input));
      const double scale = amplitude * pw::boundingBox(m.positions).diagonal();
      const std::vector<pw::Vec3> normals = pw::vertexNormals(m.positions, m.triangles);
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] += scale * u(rng) * normals[i];
      orFail(pw::writeMesh(output, m));
      std::printf("%s: %zu vertices moved by up to %.3g along their normals\n", output.c_str(),
                  m.positions.size(), scale);
    }
    if (*remeshCmd->app) {
      orFail(pw::tools::runRemeshCommand(*remeshCmd));
    } else if (*encode) {
      const pw::TriMesh mesh = orFail(pw::readMesh(input));
      auto sr = pw::detectSubdivision(mesh, maxLevels);
      pw::EncodeSource source;
      source.inputVertices = uint32_t(mesh.positions.size());
      source.inputFaces = uint32_t(mesh.triangles.size());
      if (!sr.ok() || sr->levels == 0) {  // irregular (or unclean): remesh first
        if (encode->count("--levels")) encodeRemesh.levels = maxLevels;
        sr = orFail(pw::tools::remeshForEncode(mesh, input, encodeRemesh, &source));
      }
      encodeOptions.filter = filterName == "linear" ? pw::WaveletFilter::kLinear : pw::WaveletFilter::kButterfly;
      encodeOptions.segmentation = segmentationOf(segmentName);
      source.reference = &mesh;
      pw::EncodeReport report;
      const std::vector<uint8_t> bundle = orFail(pw::encodeBundle(*sr, encodeOptions, source, &report), input);
      orFail(pw::writeFile(output, bundle));
      std::printf("%s: %llu bytes (%.3f bits per input vertex): header+index %llu, base %llu, stream %llu of %llu\n",
                  output.c_str(), (unsigned long long)report.bundleBytes, report.bitsPerInputVertex,
                  (unsigned long long)report.headerBytes, (unsigned long long)report.baseBytes,
                  (unsigned long long)report.streamBytes, (unsigned long long)report.fullStreamBytes);
      std::printf("  %d levels over %u base vertices, %zu base faces; normal share of detail energy %.3f\n",
                  sr->levels, sr->baseVertexCount, sr->baseFaces.size(), report.normalShare);
      std::printf("  %u patches (segment %s), %u seams\n", report.patches, segmentName.c_str(), report.seams);
      std::printf("  estimated PSNR %.2f dB", report.estimatedPsnr);
      if (report.measuredPsnr > 0) std::printf(", measured %.2f dB", report.measuredPsnr);
      std::printf("\n");
      for (const std::string& note : report.notes) std::printf("  note: %s\n", note.c_str());
    } else if (*segmentCmd) {
      if (pw::formatFromPath(output) != pw::MeshFormat::kPly)
        throw Failure{output + ": patch colours are per face, which only PLY holds"};
      const pw::TriMesh mesh = orFail(pw::readMesh(input));
      const pw::SemiRegularMesh sr =
          semiRegularOrFail(mesh, input, maxLevels, "segmentation needs wavelet levels to measure roughness");
      const pw::WaveletFilter filter = filterName == "linear" ? pw::WaveletFilter::kLinear : pw::WaveletFilter::kButterfly;
      pw::Partition partitions[2];
      for (int r = 0; r < 2; ++r) {
        segmentOptions.rule = r == 0 ? pw::AggregationRule::kFirstLevel : pw::AggregationRule::kCoarsest;
        partitions[r] = orFail(pw::segmentSurface(sr, filter, segmentOptions), input);
      }
      const pw::Partition& chosen = partitions[rule - 1];
      pw::WriteOptions options;
      options.faceColors = pw::patchFaceColors(chosen, sr.levels);
      orFail(pw::writeMesh(output, orFail(pw::toTriMesh(sr), input), options));
      std::printf("%s: %d levels over %u base vertices, %zu base faces; %s filter, %d clusters\n", input.c_str(),
                  sr.levels, sr.baseVertexCount, sr.baseFaces.size(), filterName.c_str(), segmentOptions.clusters);
      const pw::Partition* byRule[2] = {&partitions[0], &partitions[1]};
      std::string name = input.substr(input.find_last_of('/') + 1);
      printSegmentTable(name, byRule);
      size_t smooth = 0;
      for (uint8_t c : chosen.clusterOfPatch) smooth += c == 0;
      std::printf("%s: rule %d, %zu patches (%zu smooth, %zu rough), smooth darker\n", output.c_str(), rule,
                  chosen.patchCount(), smooth, chosen.patchCount() - smooth);
    } else if (*decode) {
      const std::vector<uint8_t> file = orFail(pw::readFile(input));
      pw::DecodeReport report;
      pw::TriMesh m;
      if (prefixBytes || (roi.empty() && !targetBytes)) {
        m = orFail(pw::decodeBundleFile(file, prefixBytes ? prefixBytes : UINT64_MAX, depth, &report), input);
      } else {
        m = orFail(pw::decodeBundleSelective(file, selectiveRequest(targetBytes, depth, roi, others), &report), input)
                .mesh;
      }
      for (const std::string& note : report.notes) std::fprintf(stderr, "patchwave: warning: %s: %s\n", input.c_str(), note.c_str());
      orFail(pw::writeMesh(output, m));
      std::printf("%s: %zu vertices, %zu faces from %llu of %zu bytes\n", output.c_str(), m.positions.size(),
                  m.triangles.size(), (unsigned long long)report.bytesUsed, file.size());
    }
  } catch (const Failure& f) {
    std::fprintf(stderr, "patchwave: error: %s\n", f.message.c_str());
    return 1;
  }
  return 0;
}
