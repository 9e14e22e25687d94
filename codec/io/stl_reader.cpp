// STL reader, binary and ASCII. STL repeats each corner in every triangle, so corners
// with exactly equal coordinates are welded into one vertex, in order of first use.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/byte_io.h"
#include "io/formats.h"
#include "io/mesh_builder.h"
#include "io/text_reader.h"

namespace patchwave::io {
namespace {

constexpr size_t kBinaryHeader = 84;  // 80 bytes of anything, then the uint32 count
constexpr size_t kBinaryTriangle = 50;

class VertexWelder {
 public:
  explicit VertexWelder(TriMesh& mesh) : mesh_(mesh) {}

  void reserve(size_t corners) { map_.reserve(corners / 2); }

  // The index of the vertex at p, adding it when new; false past 2^32-1 vertices.
  bool add(const Vec3& p, uint32_t& index) {
    Key key;
    for (int a = 0; a < 3; ++a) {
      const double c = p[a] + 0.0;  // -0 and +0 are the same position
      std::memcpy(&key[a], &c, sizeof c);
    }
    const auto [it, inserted] = map_.try_emplace(key, uint32_t(mesh_.positions.size()));
    if (inserted) {
      if (mesh_.positions.size() == UINT32_MAX) return false;
      mesh_.positions.push_back(p);
    }
    index = it->second;
    return true;
  }

 private:
  using Key = std::array<uint64_t, 3>;
  struct Hash {
    size_t operator()(const Key& k) const {
      uint64_t h = 0x9e3779b97f4a7c15ull;
      for (uint64_t v : k) {
        h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        h = (h ^ (h >> 31)) * 0xbf58476d1ce4e5b9ull;
      }
      return size_t(h ^ (h >> 29));
    }
  };

  TriMesh& mesh_;
  std::unordered_map<Key, uint32_t, Hash> map_;
};

StatusOr<TriMesh> readBinaryStl(std::string_view bytes, const std::string& name) {
  ByteReader r(bytes);
  auto error = [&](size_t at, std::string_view message) { return locatedError(name, "byte", at, message); };
  if (bytes.size() < kBinaryHeader) return error(bytes.size(), "truncated binary STL header (84 bytes needed)");
  const uint32_t count = loadScalar<uint32_t>(bytes.data() + 80, Endian::kLittle);
  const uint64_t need = kBinaryHeader + uint64_t(count) * kBinaryTriangle;
  if (need > bytes.size())
    return error(80, "the header declares " + std::to_string(count) + " triangles (" + std::to_string(need) +
                         " bytes) but the file has " + std::to_string(bytes.size()) + " bytes");
  r.skip(kBinaryHeader);

  TriMesh mesh;
  mesh.triangles.reserve(count);
  VertexWelder welder(mesh);
  welder.reserve(size_t(count) * 3);
  for (uint32_t i = 0; i < count; ++i) {
    const uint8_t* p = r.take(kBinaryTriangle) + 12;  // skip the normal
    uint32_t corner[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 v(loadScalar<float>(p + 12 * k, Endian::kLittle), loadScalar<float>(p + 12 * k + 4, Endian::kLittle),
                   loadScalar<float>(p + 12 * k + 8, Endian::kLittle));
      if (!isFinite(v))
        return error(kBinaryHeader + size_t(i) * kBinaryTriangle + 12 + 12 * k,
                     "triangle " + ordinal(i, count) + " has a non-finite coordinate");
      if (!welder.add(v, corner[k])) return Unsupported(name + ": more than 2^32-1 vertices are not supported");
    }
    addPolygon(mesh.triangles, corner, 3);
  }
  PW_RETURN_IF_ERROR(checkHasFaces(name, mesh, count));
  return mesh;
}

// Reads the next token and checks that it is the keyword `expected`.
Status expectKeyword(TextReader& t, std::string_view expected) {
  std::string_view tok;
  if (!t.token(tok)) return t.errorHere("the file ends where '" + std::string(expected) + "' was expected");
  if (!equalsIgnoreCase(tok, expected))
    return t.error("expected '" + std::string(expected) + "', found " + quoted(tok));
  return Status::Ok();
}

Status readFacet(TextReader& t, uint64_t facet, VertexWelder& welder, TriMesh& mesh, std::vector<uint32_t>& poly) {
  t.nextLine();  // the rest of "facet normal nx ny nz"
  PW_RETURN_IF_ERROR(expectKeyword(t, "outer"));
  PW_RETURN_IF_ERROR(expectKeyword(t, "loop"));
  poly.clear();
  for (;;) {
    std::string_view tok;
    if (!t.token(tok)) return t.errorHere("the file ends inside facet " + std::to_string(facet + 1));
    if (equalsIgnoreCase(tok, "endloop")) break;
    if (!equalsIgnoreCase(tok, "vertex")) return t.error("expected 'vertex' or 'endloop', found " + quoted(tok));
    double xyz[3];
    for (double& c : xyz) {
      if (!t.tokenOnLine(tok)) return t.errorHere("a vertex needs 3 coordinates");
      if (!parseDouble(tok, c)) return t.error("malformed number " + quoted(tok));
      if (!std::isfinite(c)) return t.error("non-finite coordinate " + quoted(tok));
    }
    uint32_t index;
    if (!welder.add(Vec3(xyz[0], xyz[1], xyz[2]), index)) return t.error("more than 2^32-1 vertices are not supported");
    poly.push_back(index);
  }
  if (poly.size() < 3)
    return t.error("facet " + std::to_string(facet + 1) + " has " + std::to_string(poly.size()) +
                   " vertices (at least 3 needed)");
  addPolygon(mesh.triangles, poly.data(), poly.size());
  return expectKeyword(t, "endfacet");
}

StatusOr<TriMesh> readAsciiStl(std::string_view bytes, const std::string& name) {
  TextReader t(bytes, name, /*comments=*/false);
  PW_RETURN_IF_ERROR(expectKeyword(t, "solid"));
  t.nextLine();  // the solid's name
  TriMesh mesh;
  VertexWelder welder(mesh);
  std::vector<uint32_t> poly;
  uint64_t facets = 0;
  bool open = true;  // inside "solid ... endsolid"; several solids may follow each other
  std::string_view tok;
  while (t.token(tok)) {
    if (open && equalsIgnoreCase(tok, "facet")) {
      PW_RETURN_IF_ERROR(readFacet(t, facets++, welder, mesh, poly));
    } else if (open && equalsIgnoreCase(tok, "endsolid")) {
      open = false;
      t.nextLine();
    } else if (!open && equalsIgnoreCase(tok, "solid")) {
      open = true;
      t.nextLine();
    } else {
      return t.error(std::string("expected ") + (open ? "'facet' or 'endsolid'" : "'solid'") + ", found " +
                     quoted(tok));
    }
  }
  if (open) return t.errorHere("the file ends before 'endsolid'");
  PW_RETURN_IF_ERROR(checkHasFaces(name, mesh, facets));
  return mesh;
}

}  // namespace

bool isBinaryStl(std::string_view bytes) {
  if (bytes.size() < kBinaryHeader) return false;
  const uint32_t count = loadScalar<uint32_t>(bytes.data() + 80, Endian::kLittle);
  return uint64_t(bytes.size()) == kBinaryHeader + uint64_t(count) * kBinaryTriangle;
}

StatusOr<TriMesh> readStl(std::string_view bytes, const std::string& name) {
  if (isBinaryStl(bytes)) return readBinaryStl(bytes, name);
  // Not the exact binary size: ASCII if it starts with "solid" and has no NUL byte
  // (binary triangles nearly always hold one); else binary, likely truncated, or with
  // bytes after the triangles, which are ignored.
  TextReader t(bytes, name, false);
  std::string_view first;
  if (t.token(first) && equalsIgnoreCase(first, "solid") && bytes.find('\0') == std::string_view::npos)
    return readAsciiStl(bytes, name);
  return readBinaryStl(bytes, name);
}

}  // namespace patchwave::io
