// `patchwave subdivide IN -o OUT --levels L`: midpoint 1-to-4 splits, the simplest
// semi-regular mesh.
#include <cstdio>
#include <memory>
#include <string>

#include "command_util.h"
#include "commands.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/io.h"
#include "patchwave/semi_regular.h"

namespace patchwave::tools {

namespace {

struct SubdivideCommand {
  std::string input, output;
  int levels = 1;
  bool ascii = false;
};

void runSubdivide(const SubdivideCommand& c) {
  const TriMesh m = orFail(readMesh(c.input));
  const Hierarchy h = orFail(Hierarchy::build(uint32_t(m.positions.size()), m.triangles, c.levels), c.input);
  TriMesh out;
  out.positions = midpointPositions(h, m.positions);
  out.triangles = h.faces(c.levels);
  WriteOptions options;
  options.binary = !c.ascii;
  orFail(writeMesh(c.output, out, options));
  std::printf("%s: %zu vertices, %zu faces (%d levels over %zu faces)\n", c.output.c_str(), out.positions.size(),
              out.triangles.size(), c.levels, m.triangles.size());
}

}  // namespace

Command addSubdivideCommand(CLI::App& app) {
  auto c = std::make_shared<SubdivideCommand>();
  CLI::App* subdivide = app.add_subcommand("subdivide", "Split every face 1-to-4, odd vertices at edge midpoints");
  subdivide->add_option("IN", c->input, "Input mesh")->required();
  subdivide->add_option("-o,--output", c->output, "Output mesh (PLY, OBJ, GLB)")->required();
  subdivide->add_option("--levels", c->levels, "Number of 1-to-4 splits")->check(CLI::Range(0, 10));
  subdivide->add_flag("--ascii", c->ascii, "Write ASCII PLY");
  return {subdivide, [c] { runSubdivide(*c); }};
}

}  // namespace patchwave::tools
