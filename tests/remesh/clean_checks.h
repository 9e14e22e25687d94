// Shared by the cleaning tests: what cleaning promises, and its notes.
#pragma once

#include <catch2/catch.hpp>

#include <string>

#include "patchwave/remesh.h"
#include "patchwave/topology.h"

namespace patchwave::test {

// Cleaning's promise, whatever was repaired.
inline void checkClean(const TriMesh& out) {
  const TopologyStats s = analyzeTopology(out);
  CHECK(s.manifold());
  CHECK(s.consistentlyOriented());
  CHECK(s.degenerateFaces == 0);
  CHECK(s.unreferencedVertices == 0);
}

// cleanMesh, which must succeed and keep that promise.
inline TriMesh cleaned(const TriMesh& input, CleanReport* report) {
  auto out = cleanMesh(input, {}, report);
  REQUIRE(out.ok());
  checkClean(*out);
  return std::move(out).value();
}

inline bool hasNote(const CleanReport& report, const std::string& text) {
  for (const std::string& note : report.notes)
    if (note.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace patchwave::test
