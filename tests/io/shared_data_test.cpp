// Reads the shared meshes in PATCHWAVE_SHARED_DATA (see tests/CMakeLists.txt).

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include "patchwave/io.h"

using namespace patchwave;
namespace fs = std::filesystem;

TEST_CASE("Shared meshes: every PLY reads, with the published counts", "[io][shared]") {
  const std::map<std::string, std::pair<size_t, size_t>> expected = {
      {"horse.ply", {48485, 96966}}, {"bunny.ply", {34834, 69451}}, {"igea.ply.gz", {134345, 268686}}};
  if (!fs::is_directory(PATCHWAVE_SHARED_DATA)) {
    WARN("no shared data in " PATCHWAVE_SHARED_DATA);  // ctest registers this test only when it is there
    return;
  }
  size_t files = 0, checked = 0;
  for (const auto& entry : fs::directory_iterator(PATCHWAVE_SHARED_DATA)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".ply") == std::string::npos) continue;
    INFO(name);
    auto r = readMesh(entry.path().string());
    REQUIRE(r.ok());
    CHECK(r->faceCount() > 0);
    ++files;
    const auto it = expected.find(name);
    if (it == expected.end()) continue;
    CHECK(r->vertexCount() == it->second.first);
    CHECK(r->faceCount() == it->second.second);
    ++checked;
  }
  CHECK(files >= 3);
  CHECK(checked == expected.size());
}

TEST_CASE("Shared meshes: read times", "[io][benchmark][.]") {
  for (const char* name : {"horse.ply", "bunny.ply", "igea.ply.gz"}) {
    const std::string path = std::string(PATCHWAVE_SHARED_DATA) + "/" + name;
    double best = 1e9;
    for (int i = 0; i < 5; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      auto r = readMesh(path);
      const auto t1 = std::chrono::steady_clock::now();
      REQUIRE(r.ok());
      best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
    }
    WARN(name << ": " << best * 1000 << " ms (best of 5)");
  }
}
