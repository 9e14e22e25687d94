// One mesh reader (PATCHWAVE_FUZZ_FORMAT) on arbitrary bytes: an error or a mesh whose
// faces all name existing vertices and whose coordinates are finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "patchwave/io.h"

using patchwave::MeshFormat;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto mesh = patchwave::readMeshFromMemory(bytes, PATCHWAVE_FUZZ_FORMAT, "fuzz");
  if (!mesh.ok()) {
    if (mesh.status().message().empty()) __builtin_trap();
    return 0;
  }
  for (const auto& t : mesh->triangles)
    for (uint32_t v : t)
      if (v >= mesh->positions.size()) __builtin_trap();
  for (const auto& p : mesh->positions)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) __builtin_trap();
  return 0;
}
