// PLY writer: binary little endian or ASCII, float or double coordinates, optional
// uchar red/green/blue per vertex and per face.

#include <cstdint>
#include <string>

#include "io/formats.h"
#include "io/writer_util.h"

namespace patchwave::io {

std::string encodePly(const TriMesh& mesh, const WriteOptions& options) {
  const bool vertexColors = !options.vertexColors.empty();
  const bool faceColors = !options.faceColors.empty();
  const char* coordinate = options.doublePrecision ? "double" : "float";
  // "int" indices are what most readers expect; "uint" only when int cannot hold them.
  const bool intIndices = mesh.vertexCount() <= size_t(INT32_MAX);

  std::string out = "ply\n";
  out += options.binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  out += "comment Patchwave\n";
  out += "element vertex " + std::to_string(mesh.vertexCount()) + "\n";
  for (const char* axis : {"x", "y", "z"}) out += std::string("property ") + coordinate + " " + axis + "\n";
  if (vertexColors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(mesh.faceCount()) + "\n";
  out += intIndices ? "property list uchar int vertex_indices\n" : "property list uchar uint vertex_indices\n";
  if (faceColors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "end_header\n";

  if (options.binary) {
    const size_t vertexBytes = 3 * (options.doublePrecision ? 8 : 4) + (vertexColors ? 3 : 0);
    const size_t faceBytes = 1 + 12 + (faceColors ? 3 : 0);
    out.reserve(out.size() + mesh.vertexCount() * vertexBytes + mesh.faceCount() * faceBytes);
    for (size_t i = 0; i < mesh.vertexCount(); ++i) {
      const Vec3& p = mesh.positions[i];
      for (int a = 0; a < 3; ++a) {
        if (options.doublePrecision)
          appendLittleEndian(out, p[a]);
        else
          appendLittleEndian(out, float(p[a]));
      }
      if (vertexColors) out.append(reinterpret_cast<const char*>(options.vertexColors[i].data()), 3);
    }
    for (size_t f = 0; f < mesh.faceCount(); ++f) {
      out += char(3);
      for (uint32_t v : mesh.triangles[f]) appendLittleEndian(out, v);  // same bytes for int and uint
      if (faceColors) out.append(reinterpret_cast<const char*>(options.faceColors[f].data()), 3);
    }
    return out;
  }

  auto appendColor = [&out](const Rgb& c) {
    for (uint8_t channel : c) {
      out += ' ';
      appendNumber(out, unsigned(channel));
    }
  };
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    const Vec3& p = mesh.positions[i];
    for (int a = 0; a < 3; ++a) {
      if (a) out += ' ';
      if (options.doublePrecision)
        appendNumber(out, p[a]);
      else
        appendNumber(out, float(p[a]));
    }
    if (vertexColors) appendColor(options.vertexColors[i]);
    out += '\n';
  }
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    out += '3';
    for (uint32_t v : mesh.triangles[f]) {
      out += ' ';
      appendNumber(out, v);
    }
    if (faceColors) appendColor(options.faceColors[f]);
    out += '\n';
  }
  return out;
}

}  // namespace patchwave::io
