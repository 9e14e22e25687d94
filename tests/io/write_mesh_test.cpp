#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "io/formats.h"
#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Names in `dir`, so that tests can see that no temporary file was left behind.
std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

TEST_CASE("writeMesh replaces a file and leaves no temporary", "[io][write]") {
  const std::string dir = tempDir() + "/atomic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = dir + "/mesh.ply";
  { std::ofstream(path) << "old"; }
  REQUIRE(writeMesh(path, icosahedron()).ok());
  CHECK(listing(dir) == std::vector<std::string>{"mesh.ply"});
  auto r = readMesh(path);
  REQUIRE(r.ok());
  CHECK(r->faceCount() == 20);
  CHECK((fs::status(path).permissions() & fs::perms::others_read) != fs::perms::none);
}

TEST_CASE("writeMesh failures leave nothing behind and keep the old file", "[io][write][errors]") {
  const std::string dir = tempDir() + "/failures";
  fs::remove_all(dir);
  fs::create_directories(dir + "/occupied.ply");  // a folder where the file should go
  std::ofstream(dir + "/occupied.ply/inside") << "x";

  const std::string blocked = dir + "/occupied.ply";
  Status s = writeMesh(blocked, icosahedron());
  CHECK(s.code() == StatusCode::kIoError);
  CHECK(s.message().rfind(blocked + ": cannot write: ", 0) == 0);
  CHECK(listing(dir) == std::vector<std::string>{"occupied.ply"});
  CHECK(slurp(dir + "/occupied.ply/inside") == "x");

  const std::string nowhere = dir + "/missing/mesh.obj";
  s = writeMesh(nowhere, icosahedron());
  CHECK(s.code() == StatusCode::kIoError);
  CHECK(s.message().rfind(nowhere + ": cannot write: No such file or directory", 0) == 0);

  s = writeMesh(dir + "/mesh.stl", icosahedron());
  CHECK(s.code() == StatusCode::kInvalidArgument);
  CHECK(s.message() ==
        dir + "/mesh.stl: cannot write STL files (the name must end in .ply, .obj or .glb, optionally with .gz)");
  CHECK(listing(dir) == std::vector<std::string>{"occupied.ply"});
}

TEST_CASE("writeFileAtomically writes exact bytes", "[io][write]") {
  const std::string dir = tempDir() + "/bytes";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bytes("a\0b\r\n", 5);
  REQUIRE(io::writeFileAtomically(dir + "/f.bin", bytes).ok());
  CHECK(slurp(dir + "/f.bin") == bytes);
  CHECK(listing(dir) == std::vector<std::string>{"f.bin"});
}
