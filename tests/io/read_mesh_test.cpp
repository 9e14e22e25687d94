#include <catch2/catch.hpp>

#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "io/formats.h"
#include "io/io_test_util.h"
#include "patchwave/io.h"

using namespace patchwave;
using namespace patchwave::test;

namespace {

// gzip made with zlib directly, independently of the library's own writer.
std::string gzipped(const std::string& data) {
  z_stream zs{};
  REQUIRE(deflateInit2(&zs, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK);
  std::string out(deflateBound(&zs, uLong(data.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = uInt(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = uInt(out.size());
  REQUIRE(deflate(&zs, Z_FINISH) == Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

const std::string kObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const std::string kOff = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
const std::string kPly =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
const std::string kStl =
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid "
    "t\n";

void checkTriangle(const StatusOr<TriMesh>& r) {
  REQUIRE(r.ok());
  CHECK(r->vertexCount() == 3);
  CHECK(r->triangles == std::vector<Triangle>{{0, 1, 2}});
}

}  // namespace

TEST_CASE("Format from the file name", "[io]") {
  CHECK(formatFromPath("a.obj") == MeshFormat::kObj);
  CHECK(formatFromPath("dir.v2/A.PLY") == MeshFormat::kPly);
  CHECK(formatFromPath("x.ply.gz") == MeshFormat::kPly);
  CHECK(formatFromPath("x.Off.GZ") == MeshFormat::kOff);
  CHECK(formatFromPath("x.stl") == MeshFormat::kStl);
  CHECK(formatFromPath("x.gltf") == MeshFormat::kGltf);
  CHECK(formatFromPath("x.glb") == MeshFormat::kGlb);
  CHECK(formatFromPath("x.gz") == MeshFormat::kUnknown);
  CHECK(formatFromPath("ply") == MeshFormat::kUnknown);
  CHECK(formatFromPath(".obj") == MeshFormat::kUnknown);
  CHECK(formatFromPath("dir.obj/mesh") == MeshFormat::kUnknown);
  CHECK(std::string(formatName(MeshFormat::kGlb)) == "GLB");
  CHECK(std::string(formatName(MeshFormat::kUnknown)) == "unknown");
}

TEST_CASE("Format from the content when the name does not tell", "[io]") {
  checkTriangle(readFile("obj.dat", "# exported\n\n" + kObj));
  checkTriangle(readFile("off.dat", "# comment first\n" + kOff));
  checkTriangle(readFile("ply.dat", kPly));
  checkTriangle(readFile("stl.dat", "\xEF\xBB\xBF" + kStl));
  std::string binary(80, '\0');
  binary += std::string("\x01\0\0\0", 4);
  ByteBuilder b;
  b.text(binary);
  for (float v : {0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.put(v);
  b.put(uint16_t(0));
  checkTriangle(readFile("binary_stl.dat", b.bytes()));
  CHECK(io::sniffFormat(b.bytes()) == MeshFormat::kStl);
  CHECK(io::sniffFormat("glTF\x02") == MeshFormat::kGlb);
  CHECK(io::sniffFormat("  {\"asset\": {}}") == MeshFormat::kGltf);
  CHECK(io::sniffFormat("NOFF\n") == MeshFormat::kOff);
  CHECK(io::sniffFormat("o thing\nv 1 2 3\n") == MeshFormat::kObj);
  CHECK(io::sniffFormat("hello world") == MeshFormat::kUnknown);
}

TEST_CASE("gzip: by name, by magic bytes, in memory", "[io][gz]") {
  checkTriangle(readFile("triangle.ply.gz", gzipped(kPly)));
  checkTriangle(readFile("triangle_obj.gz", gzipped(kObj)));  // format sniffed after inflating
  checkTriangle(readFile("triangle_gz.off", gzipped(kOff)));  // gzip found by its magic bytes
  checkTriangle(readFile("members.obj.gz", gzipped("v 0 0 0\nv 1 0 0\n") + gzipped("v 0 1 0\nf 1 2 3\n")));
  checkTriangle(readMeshFromMemory(gzipped(kStl), MeshFormat::kUnknown, "memory"));

  // The library's own writer gzips "*.gz" names.
  const std::string path = writeTempFile("written.obj.gz", "");
  REQUIRE(writeMesh(path, torus(8, 5)).ok());
  auto r = readMesh(path);
  REQUIRE(r.ok());
  checkSameMesh(*r, torus(8, 5));
}

TEST_CASE("gzip errors: corrupt, truncated, trailing junk", "[io][gz][errors]") {
  const std::string gz = gzipped(kPly + std::string(2000, ' '));
  std::string corrupt = gz;
  corrupt[gz.size() / 2] ^= 0x55;
  corrupt[gz.size() / 2 + 1] ^= 0x55;
  checkFileError("corrupt.ply.gz", corrupt, "corrupt gzip data");
  std::string crc = gz;
  crc[gz.size() - 6] ^= 1;  // the CRC-32 in the trailer
  checkFileError("crc.ply.gz", crc, "corrupt gzip data (incorrect data check)");
  checkFileError("truncated.ply.gz", gz.substr(0, gz.size() - 9), "truncated gzip data");
  checkFileError("junk.ply.gz", gz + "junk",
                 "byte " + std::to_string(gz.size()) + ": unexpected data after the end of the gzip stream");
  checkFileError("header.ply.gz", std::string("\x1f\x8b\x08", 3), "gzip data");
  checkFileError("empty.ply.gz", gzipped(""), "the gzip stream holds no data");
}

TEST_CASE("Errors: missing file, a folder, an empty file, unknown content", "[io][errors]") {
  const std::string missing = tempDir() + "/does-not-exist.ply";
  checkError(readMesh(missing), missing, "cannot open: No such file or directory", StatusCode::kIoError);
  const std::string dir = tempDir();
  checkError(readMesh(dir), dir, "cannot read", StatusCode::kIoError);
  checkFileError("empty.obj", "", "the file is empty");
  checkFileError("unknown.xyz", "hello, world\n", "unknown format");
  checkFileError("binary.bin", std::string("\x00\x01\x02\x03\x04", 5), "unknown format");
}

TEST_CASE("Damaged files of every format fail cleanly", "[io][errors]") {
  // Valid files, then random byte changes, cuts and repeats; each read must return
  // (a mesh or an error naming the file), never crash or hang.
  std::vector<std::pair<std::string, MeshFormat>> samples = {
      {kObj, MeshFormat::kObj}, {kOff, MeshFormat::kOff}, {kPly, MeshFormat::kPly}, {kStl, MeshFormat::kStl}};
  const std::string dir = tempDir();
  for (const char* name : {"damage.ply", "damage.glb", "damage.obj"}) {
    WriteOptions options;
    options.vertexColors.assign(icosahedron().vertexCount(), Rgb{1, 2, 3});
    REQUIRE(writeMesh(dir + "/" + name, icosahedron(), options).ok());
    std::ifstream in(dir + "/" + name, std::ios::binary);
    samples.push_back(
        {std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), formatFromPath(name)});
  }
  samples.push_back({gzipped(samples.back().first), MeshFormat::kUnknown});
  std::mt19937 rng(12345);
  for (const auto& [bytes, format] : samples) {
    for (int trial = 0; trial < 300; ++trial) {
      std::string damaged = bytes;
      const int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits && !damaged.empty(); ++e) {
        const size_t at = rng() % damaged.size();
        switch (rng() % 4) {
          case 0:
            damaged[at] = char(rng());
            break;
          case 1:
            damaged.resize(at);
            break;
          case 2:
            damaged.insert(at, damaged.substr(at, rng() % 16));
            break;
          default:
            damaged[at] = "0123456789 -.\n/e"[rng() % 16];
            break;
        }
      }
      auto r = readMeshFromMemory(damaged, rng() % 2 ? format : MeshFormat::kUnknown, "damaged");
      if (!r.ok()) {
        INFO(r.status().message());
        CHECK(r.status().message().rfind("damaged: ", 0) == 0);
      } else {
        bool valid = r->faceCount() > 0;
        for (const Triangle& t : r->triangles)
          for (uint32_t v : t) valid = valid && v < r->vertexCount();
        CHECK(valid);
      }
    }
  }
}
