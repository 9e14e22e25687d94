// Byte and number output shared by the writers.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "core/byte_io.h"
#include "io/mesh_builder.h"

namespace patchwave::io {

// Appends v in little-endian byte order (PLY binary and GLB are little endian).
template <class T>
void appendLittleEndian(std::string& out, T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (kHostEndian != Endian::kLittle) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

// Shortest text that reads back as exactly the same value.
template <class T>
void appendNumber(std::string& out, T v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, r.ptr);
}

}  // namespace patchwave::io
