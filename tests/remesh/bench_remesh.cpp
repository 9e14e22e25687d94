// Remeshing benchmark over the shared meshes: one row per mesh (quality, topology, time,
// peak memory). Not run in CI. Usage:
//   build/tests/remesh/bench_remesh [--levels L] [--base-faces N] [--max-vertices N]
//                                   [--vertex-ratio R] [MESH ...]
// MESH is a name in ../shared/data (without .ply) or a path; default: the eight below.
// Each mesh runs in a child process so that its peak memory is its own.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "patchwave/io.h"
#include "patchwave/remesh.h"

using namespace patchwave;

namespace {

int runOne(const std::string& name, const std::string& path, const RemeshOptions& options, int out) {
  const auto t0 = std::chrono::steady_clock::now();
  auto mesh = readMesh(path);
  if (!mesh.ok()) {
    dprintf(out, "%-11s error: %s\n", name.c_str(), mesh.status().message().c_str());
    return 1;
  }
  RemeshReport r;
  auto sr = remesh(*mesh, options, &r);
  const double remeshSeconds = r.cleanSeconds + r.decimateSeconds + r.resampleSeconds;
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!sr.ok()) {
    dprintf(out, "%-11s error: %s\n", name.c_str(), sr.status().message().c_str());
    return 1;
  }
  const size_t v = sr->positions.size();
  char topo[64];
  std::snprintf(topo, sizeof topo, "g%lld b%zu %s", r.outputTopology.genus, r.outputTopology.boundaryLoops,
                r.topologyPreserved ? "yes" : "NO");
  dprintf(out, "%-11s %7zu %7zu %5.2f %2d %5zu %6.2f %9.3e %9.3e %6.2f %6.2f %6.3f %4zu/%-5zu %-10s %6.2f %6.2f",
          name.c_str(), mesh->positions.size(), v, double(v) / double(mesh->positions.size()), r.levels, r.baseFaces,
          r.distance.psnr, r.distance.rms, r.distance.hausdorff, 100 * r.details.overall.normalShare(),
          r.minAngleDegrees, 100 * r.sliverShare, r.flippedVsParent, r.flippedVsInput, topo, remeshSeconds, total);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  RemeshOptions options;
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 < argc && a == "--levels")
      options.levels = std::atoi(argv[++i]);
    else if (i + 1 < argc && a == "--base-faces")
      options.baseFaces = std::strtoull(argv[++i], nullptr, 10);
    else if (i + 1 < argc && a == "--max-vertices")
      options.maxVertices = std::strtoull(argv[++i], nullptr, 10);
    else if (i + 1 < argc && a == "--vertex-ratio")
      options.vertexRatio = std::atof(argv[++i]);
    else
      names.push_back(a);
  }
  if (names.empty())
    names = {"horse", "bunny", "venus", "nefertiti", "rocker-arm", "fertility", "camelhead", "casting"};
  std::printf("%-11s %7s %7s %5s %2s %5s %6s %9s %9s %6s %6s %6s %10s %-10s %6s %6s %7s\n", "mesh", "in V", "SR V",
              "ratio", "L", "F0", "PSNR", "RMS", "Hausdorff", "n%", "minang", "<5deg%", "flip p/in", "topology",
              "rem s", "all s", "peak MB");
  std::fflush(stdout);
  int failures = 0;
  for (const std::string& n : names) {
    const std::string path =
        n.find('/') != std::string::npos ? n : std::string(PATCHWAVE_SHARED_DATA) + "/" + n + ".ply";
    int fds[2];
    if (pipe(fds) != 0) return 2;
    const pid_t pid = fork();
    if (pid == 0) {
      close(fds[0]);
      _exit(runOne(n, path, options, fds[1]));
    }
    close(fds[1]);
    std::string row;
    char buf[512];
    ssize_t k;
    while ((k = read(fds[0], buf, sizeof buf)) > 0) row.append(buf, size_t(k));
    close(fds[0]);
    int status = 0;
    struct rusage usage;
    wait4(pid, &status, 0, &usage);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failures;
    std::printf("%s %7.0f\n", row.c_str(), double(usage.ru_maxrss) / 1024.0);
    std::fflush(stdout);
  }
  std::printf(
      "\nPSNR = 20 log10(bbox diagonal / symmetric RMS) against the input; n%% = normal share of the\n"
      "Butterfly detail energy in decoder frames; <5deg%% = share of faces with an angle below 5 degrees;\n"
      "flips vs parent / vs the input's smoothed normal at the point nearest each face's centroid;\n"
      "rem s = remeshing time without measuring; all s includes reading and measuring.\n"
      "Reproduce: build/tests/remesh/bench_remesh");
  for (int i = 1; i < argc; ++i) std::printf(" %s", argv[i]);
  std::printf("\n");
  return failures ? 1 : 0;
}
