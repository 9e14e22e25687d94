// bench_metric: times the surface distance on ~100k-face pairs with the default sample
// count (10 x faces per direction, ~1M samples each way).
//
//   bench_metric [--threads N] [--samples N] [--data DIR]
//
// Pairs: a torus against a copy with every vertex pushed along its normal by noise; a UV
// sphere against an icosphere (the same surface, tessellated differently); and, when
// DIR/horse.ply exists (DIR defaults to the shared data folder), the Cyberware horse
// against a noisy copy. The target is under 5 s per pair on a 2-core machine.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "patchwave/metric.h"
#include "support/test_meshes.h"

#ifndef PATCHWAVE_SHARED_DATA
#define PATCHWAVE_SHARED_DATA ""
#endif

namespace {

using patchwave::TriMesh;
using patchwave::Vec3;

constexpr double kBudgetSeconds = 5.0;

// Deterministic noise in [-1, 1] from an integer (splitmix64 finaliser).
double noise(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  return double(x >> 11) / double(1ull << 52) - 1.0;
}

// Every vertex moved along its (area-weighted) normal by up to `amplitude`.
TriMesh perturbed(const TriMesh& mesh, double amplitude) {
  std::vector<Vec3> normal(mesh.vertexCount(), Vec3::Zero());
  for (const auto& t : mesh.triangles) {
    const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (uint32_t v : t) normal[v] += n;
  }
  TriMesh out = mesh;
  for (size_t v = 0; v < out.vertexCount(); ++v) {
    if (normal[v].squaredNorm() > 0) out.positions[v] += amplitude * noise(v) * normal[v].normalized();
  }
  return out;
}

TriMesh icosphere(int levels) {
  TriMesh mesh = patchwave::test::midpointSubdivide(patchwave::test::icosahedron(), levels);
  for (Vec3& p : mesh.positions) p.normalize();
  return mesh;
}

// Just enough binary little-endian PLY for the shared meshes: scalar vertex properties
// (x, y, z among them) and a face list of integer indices. The project's real reader
// lives in codec/io; the benchmark stays independent of it.
bool readPly(const std::string& path, TriMesh& mesh, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return error = "cannot open " + path, false;
  auto sizeOf = [](const std::string& type) -> int {
    if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
    if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
    if (type == "int" || type == "uint" || type == "int32" || type == "uint32") return 4;
    if (type == "float" || type == "float32") return 4;
    if (type == "double" || type == "float64") return 8;
    return 0;
  };
  struct Property {
    std::string name, type, countType;  // countType empty unless a list
  };
  struct Element {
    std::string name;
    size_t count = 0;
    std::vector<Property> properties;
  };
  std::vector<Element> elements;
  std::string line;
  bool binaryLe = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "format") {
      std::string format;
      words >> format;
      binaryLe = format == "binary_little_endian";
    } else if (word == "element") {
      Element e;
      words >> e.name >> e.count;
      elements.push_back(e);
    } else if (word == "property" && !elements.empty()) {
      Property p;
      words >> p.type;
      if (p.type == "list") words >> p.countType >> p.type;
      words >> p.name;
      if (!sizeOf(p.type) || (!p.countType.empty() && !sizeOf(p.countType))) {
        return error = "unsupported property type in " + path, false;
      }
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      break;
    }
  }
  if (!binaryLe) return error = path + " is not binary little-endian PLY", false;

  auto readScalar = [&](const std::string& type) -> double {
    unsigned char bytes[8] = {};
    in.read(reinterpret_cast<char*>(bytes), sizeOf(type));
    auto as = [&](auto value) {
      std::memcpy(&value, bytes, sizeof value);
      return double(value);
    };
    if (type == "char" || type == "int8") return as(int8_t());
    if (type == "uchar" || type == "uint8") return as(uint8_t());
    if (type == "short" || type == "int16") return as(int16_t());
    if (type == "ushort" || type == "uint16") return as(uint16_t());
    if (type == "int" || type == "int32") return as(int32_t());
    if (type == "uint" || type == "uint32") return as(uint32_t());
    if (type == "float" || type == "float32") return as(float());
    return as(double());
  };
  for (const Element& e : elements) {
    for (size_t i = 0; i < e.count && in; ++i) {
      Vec3 p = Vec3::Zero();
      std::vector<uint32_t> polygon;
      for (const Property& property : e.properties) {
        if (!property.countType.empty()) {
          const size_t n = size_t(readScalar(property.countType));
          for (size_t k = 0; k < n; ++k) polygon.push_back(uint32_t(readScalar(property.type)));
          continue;
        }
        const double value = readScalar(property.type);
        if (property.name == "x") p.x() = value;
        if (property.name == "y") p.y() = value;
        if (property.name == "z") p.z() = value;
      }
      if (e.name == "vertex") mesh.positions.push_back(p);
      if (e.name == "face") {
        for (size_t k = 2; k < polygon.size(); ++k) {
          mesh.triangles.push_back({polygon[0], polygon[k - 1], polygon[k]});
        }
      }
    }
  }
  if (!in) return error = path + " is truncated", false;
  return true;
}

bool runPair(const char* name, const TriMesh& a, const TriMesh& b, const patchwave::MetricOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto result = patchwave::surfaceDistance(a, b, options);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result.ok()) {
    std::printf("%s: error: %s\n", name, result.status().message().c_str());
    return false;
  }
  const patchwave::SurfaceDistance& d = *result;
  std::printf("%s\n", name);
  std::printf("  faces A %zu, B %zu; vertices A %zu, B %zu\n", a.faceCount(), b.faceCount(), a.vertexCount(),
              b.vertexCount());
  std::printf("  BVH build (both)  %7.3f s\n", d.buildSeconds);
  auto direction = [](const char* label, const patchwave::OneSidedDistance& s) {
    const double queries = double(s.samples + s.vertices);
    std::printf(
        "  %s %7.3f s  %zu samples + %zu vertices  %.2f M queries/s  "
        "rms %.6g  mean %.6g  hausdorff %.6g\n",
        label, s.seconds, s.samples, s.vertices, queries / s.seconds * 1e-6, s.rms, s.mean, s.hausdorff);
  };
  direction("A -> B          ", d.forward);
  direction("B -> A          ", d.backward);
  std::printf("  total           %7.3f s  (budget %.0f s: %s)\n", total, kBudgetSeconds,
              total < kBudgetSeconds ? "ok" : "OVER");
  std::printf("  symmetric rms %.6g  hausdorff %.6g  diag %.6g  psnr %.2f dB\n", d.rms, d.hausdorff, d.diagonal,
              d.psnr);
  return total < kBudgetSeconds;
}

}  // namespace

int main(int argc, char** argv) {
  patchwave::MetricOptions options;
  std::string dataDir = PATCHWAVE_SHARED_DATA;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--threads" && i + 1 < argc) {
      options.threads = unsigned(std::stoul(argv[++i]));
    } else if (arg == "--samples" && i + 1 < argc) {
      options.samples = std::stoull(argv[++i]);
    } else if (arg == "--data" && i + 1 < argc) {
      dataDir = argv[++i];
    } else {
      std::printf("usage: %s [--threads N] [--samples N] [--data DIR]\n", argv[0]);
      return 2;
    }
  }
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
#ifdef PATCHWAVE_BUILD_DIR
  std::printf("reproduce: cmake --build %s --target bench_metric && %s\n", PATCHWAVE_BUILD_DIR, command.c_str());
#else
  std::printf("reproduce: %s\n", command.c_str());
#endif
  std::printf("threads %u (0 = all %u hardware threads), samples %s\n", options.threads,
              std::thread::hardware_concurrency(),
              options.samples ? std::to_string(options.samples).c_str() : "default (10 x faces)");

  bool ok = true;
  {
    const TriMesh torus = patchwave::test::torus(224, 224);  // 100,352 faces
    ok &= runPair("torus 224x224 vs noisy copy (normal noise 0.002)", torus, perturbed(torus, 0.002), options);
  }
  {
    const TriMesh uv = patchwave::test::uvSphere(159, 316);  // 99,856 faces
    ok &= runPair("uv sphere 159x316 vs icosphere level 6 (81,920 faces)", uv, icosphere(6), options);
  }
  const std::string horsePath = dataDir + "/horse.ply";
  if (!dataDir.empty() && std::ifstream(horsePath).good()) {
    TriMesh horse;
    std::string error;
    if (!readPly(horsePath, horse, error)) {
      std::printf("horse: %s\n", error.c_str());
      ok = false;
    } else {
      const double amplitude = 1e-3 * patchwave::boundingBox(horse.positions).diagonal();
      ok &= runPair("horse.ply vs noisy copy (normal noise 0.1% of diag)", horse, perturbed(horse, amplitude), options);
    }
  } else {
    std::printf("horse: skipped (%s not found)\n", horsePath.c_str());
  }
  std::printf("%s\n", ok ? "all pairs within budget" : "some pair failed or went over budget");
  return ok ? 0 : 1;
}
