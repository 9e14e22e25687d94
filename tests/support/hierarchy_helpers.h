// The hierarchy of a generated base, for tests (fails the test if the base is invalid).
#pragma once

#include <catch2/catch.hpp>

#include "hierarchy/hierarchy.h"
#include "patchwave/mesh.h"

namespace patchwave::test {

inline Hierarchy buildOf(const TriMesh& base, int levels) {
  auto h = Hierarchy::build(uint32_t(base.positions.size()), base.triangles, levels);
  REQUIRE(h.ok());
  return std::move(h).value();
}

}  // namespace patchwave::test
