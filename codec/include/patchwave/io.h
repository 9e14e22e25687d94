// Reading and writing mesh files.
//
// Readers: OBJ (polygons fan-triangulated), PLY (ASCII, binary little/big endian),
// OFF, STL (ASCII and binary), glTF/GLB, and a .gz of any of them. Errors name the file
// and the first problem with its line (text) or byte offset (binary). Counts a header
// declares are checked against the bytes available before anything is allocated.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "patchwave/mesh.h"
#include "patchwave/status.h"

namespace patchwave {

enum class MeshFormat { kUnknown, kObj, kPly, kOff, kStl, kGltf, kGlb };

// Format from the file name (a trailing .gz is skipped), e.g. "a.ply.gz" -> kPly.
MeshFormat formatFromPath(std::string_view path);
const char* formatName(MeshFormat format);

// Reads any supported file; the format comes from the name, or from the content's
// magic bytes when the extension is unknown.
StatusOr<TriMesh> readMesh(const std::string& path);

// Reads a mesh held in memory. `name` is used in messages; `baseDir` resolves external
// glTF buffers (empty: external buffers are refused).
StatusOr<TriMesh> readMeshFromMemory(std::string_view bytes, MeshFormat format,
                                     const std::string& name, const std::string& baseDir = "");

struct WriteOptions {
  bool binary = true;               // PLY: binary little endian (else ASCII)
  std::vector<Rgb> vertexColors;    // PLY and GLB: per-vertex colours (empty = none)
  std::vector<Rgb> faceColors;      // PLY: per-face colours (empty = none)
};

// Writes PLY, OBJ or GLB, chosen by extension. The file is written to a temporary name
// and renamed into place, so a failure never leaves a partial file or clobbers the old one.
Status writeMesh(const std::string& path, const TriMesh& mesh, const WriteOptions& options = {});

}  // namespace patchwave
