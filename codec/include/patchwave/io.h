// Reading and writing mesh files.
//
// Readers: OBJ (polygons fan-triangulated), PLY (ASCII, binary little/big endian),
// OFF, STL (ASCII and binary), glTF/GLB, and a .gz of any of them. Errors name the file
// and the first problem with its line (text) or byte offset (binary). Counts a header
// declares are checked against the bytes available before anything is allocated.
//
// What the readers keep and drop:
//  - Positions only; normals, texture coordinates, colours and materials are skipped.
//  - Polygons become a fan of triangles around their first corner.
//  - Degenerate triangles (a repeated vertex index) are dropped without an error, so
//    the face count may be lower than the file's. Unreferenced vertices are kept.
//  - A file that yields no face at all is an error.
//  - Non-finite coordinates (nan, inf) are an error.
//  - OBJ: a face may use only vertices defined above it (as relative indices require).
//  - OFF: each vertex and each face on a line of its own (extra columns are skipped).
//  - STL: corners with exactly equal coordinates are welded into one vertex.
//  - glTF: the TRIANGLES primitives of the meshes the default scene (else scene 0)
//    draws, with node transforms applied (a mirroring transform flips the winding back);
//    with no scene, every mesh once, untransformed. Each primitive brings its own
//    vertices (none are shared or welded). POSITION must be float; indices may be any
//    unsigned type, or absent. Sparse accessors are not supported. External buffers
//    are read from beside the file, never for a mesh read from memory without baseDir.
//  - In a .gz, byte offsets in messages count in the decompressed data.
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
// magic bytes when the extension is unknown. gzip is found by its magic bytes, whatever
// the name. Messages start with `path`.
StatusOr<TriMesh> readMesh(const std::string& path);

// Reads a mesh held in memory, as readMesh does (kUnknown: from the content). `name` is
// used in messages; `baseDir` resolves external glTF buffers (empty: they are refused).
StatusOr<TriMesh> readMeshFromMemory(std::string_view bytes, MeshFormat format, const std::string& name,
                                     const std::string& baseDir = "");

struct WriteOptions {
  bool binary = true;             // PLY: binary little endian (else ASCII)
  bool doublePrecision = false;   // PLY: x, y, z as double (exact) rather than float
  std::vector<Rgb> vertexColors;  // PLY, GLB and OBJ: per-vertex colours (empty = none)
  std::vector<Rgb> faceColors;    // PLY: per-face colours (empty = none)
};

// Writes PLY, OBJ or GLB, chosen by extension; a further ".gz" gzips the file. The file
// is written to a temporary name and renamed into place, so a failure never leaves a
// partial file or clobbers the old one.
//  - PLY: uchar red/green/blue vertex and face properties for the colours.
//  - OBJ: coordinates in full double precision; colours as "v x y z r g b" in [0, 1].
//  - GLB: float32 positions, uint32 indices, colours as normalized uchar COLOR_0, with
//    the bytes as given (glTF defines COLOR_0 as linear, not sRGB).
// The mesh must have faces, indices in range and finite coordinates, and a colour list
// must have one entry per vertex (face); otherwise kInvalidArgument and nothing is written.
Status writeMesh(const std::string& path, const TriMesh& mesh, const WriteOptions& options = {});

// Whole files as bytes (bundles and the like). writeFile is atomic like writeMesh.
StatusOr<std::vector<uint8_t>> readFile(const std::string& path);
Status writeFile(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace patchwave
