// OBJ writer: "v x y z" (with the common "r g b" extension in [0, 1] when vertex
// colours are given) and "f a b c", 1-based. Coordinates are written in full precision.

#include <string>

#include "io/formats.h"
#include "io/writer_util.h"

namespace patchwave::io {

std::string encodeObj(const TriMesh& mesh, const WriteOptions& options) {
  const bool colors = !options.vertexColors.empty();
  std::string out = "# Patchwave\n";
  out.reserve(mesh.vertexCount() * 40 + mesh.faceCount() * 24);
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    out += 'v';
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      appendNumber(out, mesh.positions[i][a]);
    }
    if (colors)
      for (uint8_t channel : options.vertexColors[i]) {
        out += ' ';
        appendNumber(out, channel / 255.0);
      }
    out += '\n';
  }
  for (const Triangle& t : mesh.triangles) {
    out += 'f';
    for (uint32_t v : t) {
      out += ' ';
      appendNumber(out, uint64_t(v) + 1);
    }
    out += '\n';
  }
  return out;
}

}  // namespace patchwave::io
