// bench_decode: native in-process decode time of a bundle, the reference the WebAssembly
// benchmark (tests/node/bench_decode.mjs) divides by. Times the work the module does for
// Bundle.geometry(): the whole decode (index, Draco base, stream, synthesis), then the
// renderer's arrays (float32 positions, vertex normals, patch ids).
//
//   bench_decode BUNDLE.pwb [--repeat N] [--depth D] [--return-memory]   prints one JSON line
//
// The WebAssembly heap never shrinks, so a decode there reuses the pages of the last one.
// glibc by default unmaps large blocks on free and faults them in again on every decode
// (about 3x the time on a 65k-vertex mesh); the benchmark keeps them, as WebAssembly
// does, unless --return-memory is given. After each timed decode, one more runs step by
// step (decodeInPhases), and the JSON line gives each step's median ("phases_ms").
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <string>
#include <vector>

#include "coding/draco_base.h"
#include "geometry.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/io.h"

namespace pw = patchwave;

namespace {

double milliseconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// One decode step by step, as decodeBundleFile and the module's decodeBundle run it, each
// step timed (milliseconds, added to `phase`): open (header, index, base CRC), the Draco
// base, the hierarchy and patch layout (setBaseMesh), the streams (trees and zerotree
// decoding), synthesis (mesh()), the renderer's arrays.
bool decodeInPhases(const std::vector<uint8_t>& file, int level, const std::vector<uint16_t>& baseFacePatch,
                    std::vector<std::vector<double>>* phase) {
  using clock = std::chrono::steady_clock;
  auto t = clock::now();
  auto lap = [&](size_t i) {
    const auto now = clock::now();
    (*phase)[i].push_back(milliseconds(now - t));
    t = now;
  };
  auto opened = pw::openBundleFile(file.data(), file.size());
  if (!opened.ok()) return false;
  lap(0);
  auto base = pw::decodeBaseMesh(opened->baseDraco.data, opened->baseDraco.size);
  if (!base.ok()) return false;
  lap(1);
  if (!opened->decoder.setBaseMesh(*base).ok()) return false;
  lap(2);
  if (!pw::feedBundleFile(&opened->decoder, file.data(), file.size(), nullptr).ok()) return false;
  lap(3);
  auto mesh = opened->decoder.mesh(level);
  if (!mesh.ok()) return false;
  lap(4);
  std::vector<float> positions, normals;
  std::vector<uint16_t> patchIds;
  pw::floatPositions(mesh->positions, &positions);
  pw::areaWeightedNormals(mesh->positions, mesh->triangles, &normals);
  pw::vertexPatchIds(mesh->triangles, level, baseFacePatch, uint32_t(mesh->positions.size()), &patchIds);
  lap(5);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  int repeat = 10, depth = -1;
  bool returnMemory = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--depth") && i + 1 < argc)
      depth = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--return-memory"))
      returnMemory = true;
    else if (argv[i][0] != '-' && path.empty())
      path = argv[i];
    else {
      std::fprintf(stderr, "usage: bench_decode BUNDLE.pwb [--repeat N] [--depth D] [--return-memory]\n");
      return 2;
    }
  }
  if (path.empty()) {
    std::fprintf(stderr, "usage: bench_decode BUNDLE.pwb [--repeat N] [--depth D] [--return-memory]\n");
    return 2;
  }
#if defined(__GLIBC__)
  if (!returnMemory) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, -1);
  }
#endif
  auto file = pw::readFile(path);
  if (!file.ok()) {
    std::fprintf(stderr, "bench_decode: %s\n", file.status().message().c_str());
    return 1;
  }
  auto index = pw::readBundleIndex(file->data(), file->size());
  if (!index.ok()) {
    std::fprintf(stderr, "bench_decode: %s: %s\n", path.c_str(), index.status().message().c_str());
    return 1;
  }
  const int level = depth < 0 || depth > index->levels ? int(index->levels) : depth;
  const std::vector<uint16_t> baseFacePatch(index->baseFaces, 0);
  std::vector<double> decodeMs, geometryMs, totalMs;
  // Medians of each phase of decodeInPhases, run after every timed decode.
  static const char* const kPhaseNames[] = {"open", "base", "hierarchy", "streams", "synthesis", "arrays"};
  std::vector<std::vector<double>> phaseMs(6);
  size_t vertices = 0, faces = 0;
  std::vector<float> positions, normals;
  std::vector<uint16_t> patchIds;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    auto mesh = pw::decodeBundleFile(*file, UINT64_MAX, depth);
    if (!mesh.ok()) {
      std::fprintf(stderr, "bench_decode: %s: %s\n", path.c_str(), mesh.status().message().c_str());
      return 1;
    }
    const auto t1 = std::chrono::steady_clock::now();
    pw::floatPositions(mesh->positions, &positions);
    pw::areaWeightedNormals(mesh->positions, mesh->triangles, &normals);
    pw::vertexPatchIds(mesh->triangles, level, baseFacePatch, uint32_t(mesh->positions.size()), &patchIds);
    const auto t2 = std::chrono::steady_clock::now();
    decodeMs.push_back(milliseconds(t1 - t0));
    geometryMs.push_back(milliseconds(t2 - t1));
    totalMs.push_back(milliseconds(t2 - t0));
    vertices = mesh->positions.size();
    faces = mesh->triangles.size();
    if (!decodeInPhases(*file, level, baseFacePatch, &phaseMs)) {
      std::fprintf(stderr, "bench_decode: %s: the decode by phases failed\n", path.c_str());
      return 1;
    }
  }
  std::string phases;
  for (size_t i = 0; i < phaseMs.size(); ++i)
    phases += std::string(i ? ", " : "") + "\"" + kPhaseNames[i] + "\": " + std::to_string(median(phaseMs[i]));
  std::printf(
      "{\"file\": \"%s\", \"repeat\": %d, \"return_memory\": %s, \"vertices\": %zu, \"faces\": %zu, "
      "\"decode_ms\": %.3f, \"geometry_ms\": %.3f, \"total_ms\": %.3f, \"total_min_ms\": %.3f, "
      "\"phases_ms\": {%s}}\n",
      path.c_str(), repeat, returnMemory ? "true" : "false", vertices, faces, median(decodeMs), median(geometryMs),
      median(totalMs), *std::min_element(totalMs.begin(), totalMs.end()), phases.c_str());
  return 0;
}
