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
// does, unless --return-memory is given.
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
  }
  std::printf(
      "{\"file\": \"%s\", \"repeat\": %d, \"return_memory\": %s, \"vertices\": %zu, \"faces\": %zu, "
      "\"decode_ms\": %.3f, \"geometry_ms\": %.3f, \"total_ms\": %.3f, \"total_min_ms\": %.3f}\n",
      path.c_str(), repeat, returnMemory ? "true" : "false", vertices, faces, median(decodeMs), median(geometryMs),
      median(totalMs), *std::min_element(totalMs.begin(), totalMs.end()));
  return 0;
}
