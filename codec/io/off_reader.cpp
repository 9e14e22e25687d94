// OFF reader: "OFF" (or COFF, NOFF, ...), the counts "V F [E]", V vertex lines and F
// face lines "n i0 ... i(n-1)". Columns after the coordinates or the indices (colours,
// normals) are skipped, so each vertex and face must be on a line of its own. '#' starts
// a comment.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "io/formats.h"
#include "io/mesh_builder.h"
#include "io/text_reader.h"

namespace patchwave::io {

StatusOr<TriMesh> readOff(std::string_view bytes, const std::string& name) {
  TextReader t(bytes, name, /*comments=*/true);
  std::string_view tok;
  if (!t.token(tok) || !isOffKeyword(tok)) return t.error("not an OFF file (no 'OFF' keyword)");
  if (tok.find_first_of("4n") != std::string_view::npos)
    return Unsupported(name + ": " + std::string(tok) + " (not 3-dimensional) is not supported");
  const size_t keywordLine = t.tokenLine();

  uint64_t counts[2];
  for (uint64_t& c : counts) {
    if (!t.token(tok)) return t.errorHere("the file ends before the vertex and face counts");
    if (t.tokenLine() == keywordLine && tok == "BINARY") return Unsupported(name + ": binary OFF is not supported");
    if (!parseInteger(tok, c)) return t.error("bad count " + quoted(tok));
  }
  const size_t countLine = t.tokenLine();
  const uint64_t vertexCount = counts[0], faceCount = counts[1];
  if (t.tokenOnLine(tok)) {  // the edge count, unused
    uint64_t edges;
    if (!parseInteger(tok, edges)) return t.error("bad edge count " + quoted(tok));
  }
  t.nextLine();

  // Every vertex and face takes at least one token and its separator: refuse counts
  // the rest of the file cannot hold. Reservations assume the shortest complete lines,
  // "0 0 0\n" and "3 0 1 2\n", so a short file gets its own message when it is read.
  const uint64_t room = (t.remaining() + 1) / 2;
  if (vertexCount > room || faceCount > room - vertexCount)
    return t.errorAt(countLine, "the header declares " + std::to_string(vertexCount) + " vertices and " +
                                    std::to_string(faceCount) + " faces, more than the remaining " +
                                    std::to_string(t.remaining()) + " bytes can hold");
  if (vertexCount > UINT32_MAX) return Unsupported(name + ": more than 2^32-1 vertices are not supported");

  TriMesh mesh;
  mesh.positions.reserve(size_t(std::min<uint64_t>(vertexCount, (t.remaining() + 1) / 6)));
  for (uint64_t i = 0; i < vertexCount; ++i) {
    double xyz[3];
    for (int a = 0; a < 3; ++a) {
      const bool got = a == 0 ? t.token(tok) : t.tokenOnLine(tok);
      if (!got) return t.errorHere("vertex " + ordinal(i, vertexCount) + " needs 3 coordinates");
      if (!parseDouble(tok, xyz[a]))
        return t.error("malformed number " + quoted(tok) + " in vertex " + ordinal(i, vertexCount));
      if (!std::isfinite(xyz[a]))
        return t.error("vertex " + ordinal(i, vertexCount) + " has a non-finite coordinate " + quoted(tok));
    }
    mesh.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    t.nextLine();
  }

  mesh.triangles.reserve(size_t(std::min<uint64_t>(faceCount, (t.remaining() + 1) / 8)));
  std::vector<uint32_t> poly;  // grows with the indices read, not with a count from the file
  for (uint64_t i = 0; i < faceCount; ++i) {
    uint64_t n;
    if (!t.token(tok)) return t.errorHere("the file ends before face " + ordinal(i, faceCount));
    if (!parseInteger(tok, n)) return t.error("bad vertex count " + quoted(tok) + " in face " + ordinal(i, faceCount));
    if (n < 3)
      return t.error("face " + ordinal(i, faceCount) + " has " + std::to_string(n) + " vertices (at least 3 needed)");
    poly.clear();
    for (uint64_t k = 0; k < n; ++k) {
      if (!t.tokenOnLine(tok))
        return t.errorHere("face " + ordinal(i, faceCount) + " declares " + std::to_string(n) +
                           " vertices but its line lists " + std::to_string(k));
      int64_t v;
      if (!parseInteger(tok, v)) return t.error("malformed index " + quoted(tok) + " in face " + ordinal(i, faceCount));
      if (v < 0 || uint64_t(v) >= vertexCount)
        return t.error("face " + ordinal(i, faceCount) + ": vertex index " + std::to_string(v) + " out of range (" +
                       std::to_string(vertexCount) + " vertices)");
      poly.push_back(uint32_t(v));
    }
    addPolygon(mesh.triangles, poly.data(), poly.size());
    t.nextLine();  // colour columns, if any
  }
  PW_RETURN_IF_ERROR(checkHasFaces(name, mesh, faceCount));
  return mesh;
}

}  // namespace patchwave::io
