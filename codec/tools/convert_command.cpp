// `patchwave convert IN -o OUT`: between mesh formats (by the output's extension).
#include <cstdio>
#include <memory>
#include <string>

#include "command_util.h"
#include "commands.h"
#include "patchwave/io.h"

namespace patchwave::tools {

namespace {

struct ConvertCommand {
  std::string input, output;
  bool ascii = false;
};

void runConvert(const ConvertCommand& c) {
  const TriMesh m = orFail(readMesh(c.input));
  WriteOptions options;
  options.binary = !c.ascii;
  orFail(writeMesh(c.output, m, options));
  std::printf("%s: %zu vertices, %zu faces\n", c.output.c_str(), m.positions.size(), m.triangles.size());
}

}  // namespace

Command addConvertCommand(CLI::App& app) {
  auto c = std::make_shared<ConvertCommand>();
  CLI::App* convert = app.add_subcommand("convert", "Convert a mesh between formats");
  convert->add_option("IN", c->input, "Input mesh")->required();
  convert->add_option("-o,--output", c->output, "Output mesh (PLY, OBJ, GLB)")->required();
  convert->add_flag("--ascii", c->ascii, "Write ASCII PLY");
  return {convert, [c] { runConvert(*c); }};
}

}  // namespace patchwave::tools
