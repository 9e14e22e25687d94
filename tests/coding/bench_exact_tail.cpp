// Draco settings for the exact tail (FORMAT.md): bytes, encoding and decoding time and the
// RMS distance to the input of every speed, Edgebreaker and sequential connectivity, at
// the quantisations given (default 14 bits). To reproduce:
//
//   cmake --build build --target bench_exact_tail -j2
//   ./build/tests/coding/bench_exact_tail MESH... [--bits 12,14,16]
//
// Times are the best of 3 runs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "coding/draco_base.h"
#include "patchwave/io.h"
#include "patchwave/metric.h"

using namespace patchwave;

namespace {

template <class F>
double bestMilliseconds(F&& f) {
  double best = 1e300;
  for (int run = 0; run < 3; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

std::vector<int> bitsList(const std::string& list) {
  std::vector<int> out;
  size_t at = 0;
  while (at < list.size()) {
    const size_t comma = list.find(',', at);
    out.push_back(std::stoi(list.substr(at, comma == std::string::npos ? std::string::npos : comma - at)));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return out;
}

// The quantisation error is that of the bits alone: measured once a quantisation.
void benchMesh(const std::string& path, const TriMesh& mesh, const std::vector<int>& bits) {
  std::printf("%s: %zu vertices, %zu faces\n", path.c_str(), mesh.positions.size(), mesh.triangles.size());
  std::printf("  %4s %-11s %5s %10s %8s %9s %9s %10s\n", "bits", "method", "speed", "bytes", "b/vert", "enc ms",
              "dec ms", "PSNR dB");
  for (const int b : bits) {
    double psnr = 0;
    for (const bool sequential : {false, true})
      for (int speed = 0; speed <= 10; ++speed) {
        const BaseMeshOptions options{b, speed, sequential, true};
        StatusOr<std::vector<uint8_t>> bytes = std::vector<uint8_t>{};
        const double encodeMs = bestMilliseconds([&] { bytes = encodeDracoMesh(mesh, options, "mesh"); });
        if (!bytes.ok()) {
          std::printf("  %4d %-11s %5d  %s\n", b, sequential ? "sequential" : "edgebreaker", speed,
                      bytes.status().message().c_str());
          continue;
        }
        StatusOr<TriMesh> decoded = TriMesh{};
        const double decodeMs =
            bestMilliseconds([&] { decoded = decodeDracoMesh(bytes->data(), bytes->size(), "mesh"); });
        if (decoded.ok() && psnr == 0)
          if (auto d = surfaceDistance(mesh, *decoded); d.ok()) psnr = d->psnr;
        std::printf("  %4d %-11s %5d %10zu %8.3f %9.2f %9.2f %10.2f\n", b, sequential ? "sequential" : "edgebreaker",
                    speed, bytes->size(), 8.0 * double(bytes->size()) / double(mesh.positions.size()), encodeMs,
                    decodeMs, psnr);
      }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  std::vector<int> bits{14};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--bits" && i + 1 < argc)
      bits = bitsList(argv[++i]);
    else
      paths.push_back(arg);
  }
  if (paths.empty()) {
    std::fprintf(stderr, "usage: bench_exact_tail MESH... [--bits 12,14,16]\n");
    return 2;
  }
  std::printf("bench_exact_tail: Draco of each mesh at %zu quantisation(s), every speed, both connectivity codings\n",
              bits.size());
  for (const std::string& path : paths) {
    auto mesh = readMesh(path);
    if (!mesh.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), mesh.status().message().c_str());
      return 1;
    }
    benchMesh(path, *mesh, bits);
  }
  return 0;
}
