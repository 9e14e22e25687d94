// `patchwave noise IN -o OUT --amplitude A`: uniform noise along the vertex normals, a
// known perturbation for the metric and the segmentation.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "command_util.h"
#include "commands.h"
#include "patchwave/io.h"

namespace patchwave::tools {

namespace {

struct NoiseCommand {
  std::string input, output;
  double amplitude = 1e-3;
  uint32_t seed = 1;
};

void runNoise(const NoiseCommand& c) {
  TriMesh m = orFail(readMesh(c.input));
  const double scale = c.amplitude * boundingBox(m.positions).diagonal();
  const std::vector<Vec3> normals = vertexNormals(m.positions, m.triangles);
  std::mt19937 rng(c.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] += scale * u(rng) * normals[i];
  orFail(writeMesh(c.output, m));
  std::printf("%s: %zu vertices moved by up to %.3g along their normals\n", c.output.c_str(), m.positions.size(),
              scale);
}

}  // namespace

Command addNoiseCommand(CLI::App& app) {
  auto c = std::make_shared<NoiseCommand>();
  CLI::App* noise = app.add_subcommand("noise", "Displace vertices along their normals by uniform noise");
  noise->add_option("IN", c->input, "Input mesh")->required();
  noise->add_option("-o,--output", c->output, "Output mesh")->required();
  noise->add_option("--amplitude", c->amplitude, "Largest displacement, as a fraction of the bbox diagonal")
      ->check(CLI::Range(0.0, 1.0));
  noise->add_option("--seed", c->seed, "Random seed");
  return {noise, [c] { runNoise(*c); }};
}

}  // namespace patchwave::tools
