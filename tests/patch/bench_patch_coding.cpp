// Where patch coding loses against the global chain (not a test):
//   build/tests/patch/bench_patch_coding MESH.ply [--rule 1|2]
// For a semi-regular mesh, segments it, then reports
// - detail energy and normal share, per level, for seam, border-adjacent and interior
//   coefficients, with global stencils and with patch stencils;
// - full-rate stream bytes: global details in one tree, patch details in one tree (the
//   prediction's cost alone), patch details in per-stream trees (the split's cost too);
// - the estimated error (sum of squares) at a few byte budgets for each.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "patch_tools.h"

namespace pw = patchwave;

namespace {

struct Energy {
  double n = 0, t = 0;
  size_t count = 0;
  void add(const pw::Vec3& d) {
    n += d[0] * d[0];
    t += d[1] * d[1] + d[2] * d[2];
    ++count;
  }
};

double errorAtBytes(const pw::ZerotreeStream& s, uint64_t bytes) {
  double e = s.points.front().error;
  for (const auto& p : s.points)
    if (p.bytes <= bytes) e = p.error;
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_patch_coding MESH [--rule 1|2]\n");
    return 2;
  }
  int rule = 1;
  for (int i = 2; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--rule")) rule = std::atoi(argv[i + 1]);
  auto in = pw::tools::readSemiRegular(argv[1]);
  if (!in) return 1;
  const pw::Hierarchy& h = in->h;
  const pw::SemiRegularMesh& sr = in->sr;
  const int L = h.levels();
  auto part =
      pw::tools::segmentByRule(*in, rule == 1 ? pw::AggregationRule::kFirstLevel : pw::AggregationRule::kCoarsest);
  if (!part) return 1;
  auto lb = pw::PatchLayout::build(h, part->patchOfBaseFace, uint32_t(part->patchCount()));
  auto one = pw::PatchLayout::build(h, std::vector<uint32_t>(h.faceCount(0), 0), 1);
  if (!lb.ok() || !one.ok()) return 1;
  const pw::PatchLayout& layout = *lb;
  std::printf("%s: rule %d, %u patches, %u seams, %d levels, %u coefficients\n", argv[1], rule, layout.patchCount(),
              layout.seamCount(), L, pw::coefficientCount(h));

  const std::vector<pw::Vec3> global = pw::analyzePatches(h, *one, sr.positions, {});
  const std::vector<pw::Vec3> local = pw::analyzePatches(h, layout, sr.positions, {});

  // Class of a coefficient: 0 interior (stencil sees its patch only), 1 border-adjacent
  // (some stencil vertex unavailable), 2 seam.
  std::vector<uint8_t> cls(global.size(), 0);
  for (int j = 0; j < L; ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const uint32_t k = uint32_t(pw::detailOffset(h, j)) + e;
      const uint32_t o = layout.owner(k);
      if (layout.isSeamStream(o)) {
        cls[k] = 2;
        continue;
      }
      const pw::OddStencil s = h.stencil(j, e);
      bool border = false;
      for (uint32_t w : {s.a, s.b, s.c, s.d, s.wing[0], s.wing[1], s.wing[2], s.wing[3]})
        if (w != pw::kNone && !layout.available(w, o)) border = true;
      cls[k] = border ? 1 : 0;
    }
  const char* names[3] = {"interior", "border", "seam"};
  std::printf("\nenergy (sum of squares, world units) per level and class; n%% = normal share\n");
  std::printf("%5s %-8s %8s %12s %6s %12s %6s %7s\n", "level", "class", "count", "global", "n%", "patch", "n%",
              "ratio");
  for (int j = 0; j < L; ++j)
    for (int c = 0; c < 3; ++c) {
      Energy g, p;
      for (uint32_t k = uint32_t(pw::detailOffset(h, j)); k < pw::detailOffset(h, j + 1); ++k)
        if (cls[k] == c) {
          g.add(global[k]);
          p.add(local[k]);
        }
      if (!g.count) continue;
      std::printf("%5d %-8s %8zu %12.4e %5.1f%% %12.4e %5.1f%% %7.2f\n", j, names[c], g.count, g.n + g.t,
                  100 * g.n / std::max(1e-300, g.n + g.t), p.n + p.t, 100 * p.n / std::max(1e-300, p.n + p.t),
                  (p.n + p.t) / std::max(1e-300, g.n + g.t));
    }

  const pw::QuantizerParams params{in->diagonal / 4096.0, 2};
  const std::vector<pw::ZerotreeStream> a = pw::tools::codeStreams(h, *one, global, params),
                                        b = pw::tools::codeStreams(h, *one, local, params),
                                        c = pw::tools::codeStreams(h, layout, local, params);
  auto total = [](const std::vector<pw::ZerotreeStream>& v) {
    size_t n = 0;
    for (auto& s : v) n += s.bytes.size();
    return n;
  };
  std::printf(
      "\nfull-rate stream bytes: global details, one tree %zu; patch details, one tree %zu (%+.1f%%); "
      "patch details, per-stream trees %zu (%+.1f%%)\n",
      total(a), total(b), 100.0 * (double(total(b)) / total(a) - 1), total(c),
      100.0 * (double(total(c)) / total(a) - 1));
  size_t seamBytes = 0;
  for (uint32_t s = layout.patchCount(); s < layout.streamCount(); ++s) seamBytes += c[s].bytes.size();
  std::printf("  of which seam streams %zu bytes\n", seamBytes);
  std::printf(
      "\nestimated error (sum of squares) at a budget, one tree each (the per-stream error with an ideal "
      "split is at least the one-tree figure at the same bytes)\n");
  for (double frac : {0.05, 0.1, 0.2, 0.4}) {
    const uint64_t bytes = uint64_t(frac * total(a));
    const double ea = errorAtBytes(a[0], bytes), eb = errorAtBytes(b[0], bytes);
    std::printf("  %6llu bytes: global %.4e, patch %.4e (%+.2f dB)\n", (unsigned long long)bytes, ea, eb,
                10 * std::log10(ea / eb));
  }
  return 0;
}
