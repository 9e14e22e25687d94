// The per-format entry points behind readMesh and writeMesh (io.h). Readers take the
// whole (already decompressed) file and the name to use in messages.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "patchwave/io.h"

namespace patchwave::io {

StatusOr<TriMesh> readPly(std::string_view bytes, const std::string& name);
StatusOr<TriMesh> readObj(std::string_view bytes, const std::string& name);
StatusOr<TriMesh> readOff(std::string_view bytes, const std::string& name);
StatusOr<TriMesh> readStl(std::string_view bytes, const std::string& name);
// glTF JSON or GLB, told apart by the GLB magic.
StatusOr<TriMesh> readGltf(std::string_view bytes, const std::string& name, const std::string& baseDir);

// Binary STL is recognised by its size: 84 + 50 * (triangle count in the header).
// Binary files may begin with "solid" too, so this test comes before the ASCII one.
bool isBinaryStl(std::string_view bytes);

// "OFF" with the optional prefixes that announce extra columns (COFF, NOFF, STOFF, ...).
bool isOffKeyword(std::string_view token);

// Format from the content alone; kUnknown when nothing matches.
MeshFormat sniffFormat(std::string_view bytes);

bool isGzip(std::string_view bytes);
// Inflates a gzip stream (several concatenated members are allowed).
StatusOr<std::string> gunzip(std::string_view bytes, const std::string& name);
std::string gzip(std::string_view bytes);

// Writers: the file's bytes for a mesh that writeMesh has already validated.
std::string encodePly(const TriMesh& mesh, const WriteOptions& options);
std::string encodeObj(const TriMesh& mesh, const WriteOptions& options);
StatusOr<std::string> encodeGlb(const TriMesh& mesh, const WriteOptions& options);

// Writes to a temporary file beside `path`, then renames it over `path`; on any failure
// the temporary is removed and whatever was at `path` is left as it was.
Status writeFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace patchwave::io
