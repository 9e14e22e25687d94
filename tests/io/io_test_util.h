// Helpers for the mesh file tests: hand-built binary files, error checks, mesh equality.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "patchwave/io.h"
#include "support/test_meshes.h"

namespace patchwave::test {

// Builds the bytes of a binary file, in either byte order.
class ByteBuilder {
 public:
  explicit ByteBuilder(bool bigEndian = false) : big_(bigEndian) {}
  template <class T>
  ByteBuilder& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_) std::reverse(b, b + sizeof(T));  // the tests run on little-endian hosts
    bytes_.append(b, sizeof(T));
    return *this;
  }
  ByteBuilder& text(std::string_view s) {
    bytes_.append(s);
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  bool big_;
  std::string bytes_;
};

// Writes `content` to a temp file called `name` and reads it back.
inline StatusOr<TriMesh> readFile(const std::string& name, const std::string& content) {
  return readMesh(writeTempFile(name, content));
}

// The folder writeTempFile writes to (the process's own, removed when it exits).
inline std::string tempDir() {
  const std::string marker = writeTempFile(".marker", "");
  return marker.substr(0, marker.rfind('/'));
}

// `r` failed with `code`, and its message starts with `path` and mentions `part`.
inline void checkError(const StatusOr<TriMesh>& r, const std::string& path, const std::string& part,
                       StatusCode code = StatusCode::kFormatError) {
  REQUIRE_FALSE(r.ok());
  const std::string& m = r.status().message();
  INFO("message: " << m);
  CHECK(r.status().code() == code);
  CHECK(m.rfind(path + ": ", 0) == 0);
  CHECK(m.find(part) != std::string::npos);
}

// Writes `content` under `name`, reads it, and checks the error as above.
inline void checkFileError(const std::string& name, const std::string& content, const std::string& part,
                           StatusCode code = StatusCode::kFormatError) {
  const std::string path = writeTempFile(name, content);
  checkError(readMesh(path), path, part, code);
}

// Same connectivity and positions within `tolerance` (relative to the coordinate).
inline void checkSameMesh(const TriMesh& a, const TriMesh& b, double tolerance = 0) {
  REQUIRE(a.vertexCount() == b.vertexCount());
  REQUIRE(a.faceCount() == b.faceCount());
  CHECK(a.triangles == b.triangles);
  size_t bad = 0;
  std::string first;
  for (size_t i = 0; i < a.vertexCount(); ++i)
    for (int k = 0; k < 3; ++k)
      if (std::abs(a.positions[i][k] - b.positions[i][k]) > tolerance * std::max(1.0, std::abs(a.positions[i][k])))
        if (bad++ == 0) {
          char text[96];
          std::snprintf(text, sizeof text, "vertex %zu axis %d: %.17g vs %.17g", i, k, a.positions[i][k],
                        b.positions[i][k]);
          first = text;
        }
  INFO(first);
  CHECK(bad == 0);
}

// Every coordinate rounded to float, as a float-storing format keeps it.
inline TriMesh roundedToFloat(const TriMesh& m) {
  // Into a copy: GCC 12.2 at -O2 drops an in-place x = double(float(x)) on neighbouring
  // doubles (its SLP vectorizer turns the pair into a no-op).
  TriMesh out = m;
  for (size_t i = 0; i < m.vertexCount(); ++i)
    for (int a = 0; a < 3; ++a) out.positions[i][a] = double(float(m.positions[i][a]));
  return out;
}

inline std::string base64(std::string_view data) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(data[i])) << 16;
    if (i + 1 < data.size()) v |= uint32_t(uint8_t(data[i + 1])) << 8;
    if (i + 2 < data.size()) v |= uint32_t(uint8_t(data[i + 2]));
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += i + 1 < data.size() ? alphabet[(v >> 6) & 63] : '=';
    out += i + 2 < data.size() ? alphabet[v & 63] : '=';
  }
  return out;
}

}  // namespace patchwave::test
