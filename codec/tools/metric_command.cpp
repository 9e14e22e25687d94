// `patchwave metric A B`: symmetric surface distance of B from the reference A.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_util.h"
#include "commands.h"
#include "patchwave/io.h"
#include "patchwave/metric.h"

namespace patchwave::tools {

namespace {

using nlohmann::json;

struct MetricCommand {
  std::string reference, compared;
  MetricOptions options;
  std::vector<double> region;  // xmin,ymin,zmin,xmax,ymax,zmax, or empty
  bool json = false;
};

json distanceJson(const SurfaceDistance& d) {
  auto side = [](const OneSidedDistance& s) {
    return json{{"rms", s.rms}, {"mean", s.mean}, {"hausdorff", s.hausdorff}, {"samples", s.samples}};
  };
  return {{"rms", d.rms},
          {"hausdorff", d.hausdorff},
          {"diagonal", d.diagonal},
          {"psnr", std::isfinite(d.psnr) ? json(d.psnr) : json("inf")},
          {"forward", side(d.forward)},
          {"backward", side(d.backward)}};
}

void printDistance(const SurfaceDistance& d) {
  std::printf("  A->B  rms %.6e  mean %.6e  hausdorff %.6e  (%zu samples)\n", d.forward.rms, d.forward.mean,
              d.forward.hausdorff, d.forward.samples);
  std::printf("  B->A  rms %.6e  mean %.6e  hausdorff %.6e  (%zu samples)\n", d.backward.rms, d.backward.mean,
              d.backward.hausdorff, d.backward.samples);
  std::printf("  symmetric rms %.6e (%.3g of diagonal %.6g), hausdorff %.6e\n", d.rms,
              d.diagonal > 0 ? d.rms / d.diagonal : 0.0, d.diagonal, d.hausdorff);
  std::printf("  PSNR %.2f dB\n", d.psnr);
}

void runMetric(const MetricCommand& c) {
  const TriMesh a = orFail(readMesh(c.reference));
  const TriMesh b = orFail(readMesh(c.compared));
  MetricOptions options = c.options;
  if (c.region.size() == 6) {
    options.hasRegion = true;
    options.region.min = Vec3(c.region[0], c.region[1], c.region[2]);
    options.region.max = Vec3(c.region[3], c.region[4], c.region[5]);
  }
  const SurfaceDistance d = orFail(surfaceDistance(a, b, options));
  if (c.json) {
    json j = distanceJson(d);
    j["a"] = c.reference;
    j["b"] = c.compared;
    printJson(j);
  } else {
    std::printf("%s -> %s\n", c.reference.c_str(), c.compared.c_str());
    printDistance(d);
  }
}

}  // namespace

Command addMetricCommand(CLI::App& app) {
  auto c = std::make_shared<MetricCommand>();
  CLI::App* metric = app.add_subcommand("metric", "Surface distance of B from reference A (RMS, Hausdorff, PSNR)");
  metric->add_option("A", c->reference, "Reference mesh")->required();
  metric->add_option("B", c->compared, "Compared mesh")->required();
  metric->add_option("--samples", c->options.samples, "Area samples per surface (default 10 x max faces)");
  metric->add_option("--step", c->options.step, "Sample spacing as a fraction of A's bbox diagonal");
  metric->add_option("--threads", c->options.threads, "Worker threads (default: all cores)");
  metric->add_flag("--json", c->json, "Print JSON");
  metric->add_option("--region", c->region, "Measure only inside the box xmin,ymin,zmin,xmax,ymax,zmax")
      ->delimiter(',')
      ->expected(6);
  return {metric, [c] { runMetric(*c); }};
}

}  // namespace patchwave::tools
