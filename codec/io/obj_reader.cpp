// OBJ reader: `v` and `f` lines; everything else (vt, vn, groups, materials, ...) is
// skipped. Face corners may be `i`, `i/t`, `i/t/n` or `i//n`; negative indices count back
// from the last vertex defined so far. Polygons are fan-triangulated.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "io/formats.h"
#include "io/mesh_builder.h"
#include "io/text_reader.h"

namespace patchwave::io {
namespace {

Status readVertex(TextReader& t, TriMesh& mesh) {
  double xyz[3];
  for (double& c : xyz) {
    std::string_view tok;
    if (!t.tokenOnLine(tok)) return t.errorHere("a vertex needs 3 coordinates");
    if (!parseDouble(tok, c)) return t.error("malformed number " + quoted(tok));
    if (!std::isfinite(c)) return t.error("non-finite coordinate " + quoted(tok));
  }
  // Further numbers (w, or the common r g b extension) are ignored.
  if (mesh.positions.size() == UINT32_MAX) return t.error("more than 2^32-1 vertices are not supported");
  mesh.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
  return Status::Ok();
}

Status readFace(TextReader& t, TriMesh& mesh, std::vector<uint32_t>& poly) {
  poly.clear();
  const int64_t defined = int64_t(mesh.positions.size());
  std::string_view tok;
  while (t.tokenOnLine(tok)) {
    // Only the position index matters: cut the corner at its first '/'.
    const std::string_view index = tok.substr(0, tok.find('/'));
    int64_t i;
    if (!parseInteger(index, i)) return t.error("malformed face index " + quoted(tok));
    if (i == 0) return t.error("face index 0 (OBJ indices start at 1)");
    const int64_t resolved = i > 0 ? i - 1 : defined + i;
    if (resolved < 0 || resolved >= defined)
      return t.error("face index " + std::to_string(i) + " out of range (" + std::to_string(defined) +
                     " vertices defined so far)");
    poly.push_back(uint32_t(resolved));
  }
  if (poly.size() < 3)
    return t.errorHere("a face with " + std::to_string(poly.size()) + " vertices (at least 3 needed)");
  addPolygon(mesh.triangles, poly.data(), poly.size());
  return Status::Ok();
}

}  // namespace

StatusOr<TriMesh> readObj(std::string_view bytes, const std::string& name) {
  TextReader t(bytes, name, /*comments=*/true);
  TriMesh mesh;
  std::vector<uint32_t> poly;
  uint64_t faces = 0;
  do {
    std::string_view keyword;
    if (!t.tokenOnLine(keyword)) continue;
    if (keyword == "v") {
      PW_RETURN_IF_ERROR(readVertex(t, mesh));
    } else if (keyword == "f") {
      PW_RETURN_IF_ERROR(readFace(t, mesh, poly));
      ++faces;
    }
  } while (t.nextLine());
  PW_RETURN_IF_ERROR(checkHasFaces(name, mesh, faces));
  return mesh;
}

}  // namespace patchwave::io
