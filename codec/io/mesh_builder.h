// Pieces every reader shares: error messages that name the file and the place, fan
// triangulation with the degenerate-face rule of io.h, and the final "has faces" check.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "patchwave/mesh.h"
#include "patchwave/status.h"

namespace patchwave::io {

// "name: <unit> <where>: message", e.g. "bunny.ply: byte 1234: truncated face list".
inline Status locatedError(std::string_view name, std::string_view unit, uint64_t where, std::string_view message) {
  std::string m;
  m.reserve(name.size() + unit.size() + message.size() + 24);
  m.append(name).append(": ").append(unit).append(" ").append(std::to_string(where));
  m.append(": ").append(message);
  return FormatError(std::move(m));
}

inline Status fileError(std::string_view name, std::string_view message) {
  return FormatError(std::string(name) + ": " + std::string(message));
}

// A token from the file, quoted and made printable for a message; long ones are cut.
inline std::string quoted(std::string_view token) {
  constexpr size_t kMax = 32;
  std::string s = "'";
  for (size_t i = 0; i < token.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    s += (c >= 0x20 && c < 0x7f) ? char(c) : '?';
  }
  if (token.size() > kMax) s += "...";
  return s + "'";
}

// "17 of 69451": element ordinals in messages count from 1, as a person would.
inline std::string ordinal(uint64_t index, uint64_t count) {
  return std::to_string(index + 1) + " of " + std::to_string(count);
}

inline bool isFinite(const Vec3& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

// Appends the polygon idx[0..n) as a fan around idx[0]. Triangles that repeat an index
// are dropped (io.h documents this). Indices must already be checked against the
// vertex count.
inline void addPolygon(std::vector<Triangle>& out, const uint32_t* idx, size_t n) {
  for (size_t k = 1; k + 1 < n; ++k) {
    const Triangle t{idx[0], idx[k], idx[k + 1]};
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) out.push_back(t);
  }
}

// A file of vertices only.
inline Status pointCloudError(std::string_view name, uint64_t vertices, std::string_view detail = "") {
  std::string m = "the file holds no faces";
  m.append(detail);
  if (vertices > 0)
    m.append(": a point cloud of ").append(std::to_string(vertices)).append(vertices == 1 ? " vertex" : " vertices");
  return fileError(name, m + (vertices > 0 ? ", which Patchwave does not code" : ""));
}

// The last step of every reader: a file without a single usable face is refused.
inline Status checkHasFaces(std::string_view name, const TriMesh& mesh, uint64_t facesInFile) {
  if (!mesh.triangles.empty()) return Status::Ok();
  if (facesInFile == 0) return pointCloudError(name, mesh.positions.size());
  return fileError(name, "all " + std::to_string(facesInFile) + " faces are degenerate (they repeat a vertex)");
}

}  // namespace patchwave::io
