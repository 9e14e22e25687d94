// The finest step follows the fidelity the full stream is to reach (encode/precision.cpp):
// the input's float32 precision for a semi-regular mesh, within 0.5 dB of the remesh's
// own PSNR for a remeshed one, or a PSNR the user names.
#include <catch2/catch.hpp>

#include <cmath>

#include "encode/stages.h"
#include "encode_test_util.h"
#include "patchwave/decode.h"
#include "patchwave/encode.h"
#include "patchwave/remesh.h"
#include "support/test_meshes.h"

using namespace patchwave;
using namespace patchwave::test;

namespace {

double diagonalOf(const TriMesh& m) { return boundingBox(m.positions).diagonal(); }

TriMesh decodedWhole(const std::vector<uint8_t>& file) {
  auto mesh = decodeBundleFile(file);
  REQUIRE(mesh.ok());
  return std::move(mesh).value();
}

// A bumpy sphere of irregular connectivity (poles and a seam), for the remesher.
TriMesh bumpyUvSphere() {
  TriMesh m = uvSphere(40, 60);
  for (Vec3& p : m.positions) p *= 1.0 + 0.05 * std::sin(5 * p.x()) * std::sin(4 * p.y() + 1);
  return m;
}

}  // namespace

TEST_CASE("precision: a semi-regular mesh's full stream reaches its float32 precision", "[bundle][codec]") {
  const TriMesh input = bumpySphere(4);
  const double floatPsnr = 20 * std::log10(diagonalOf(input) / encode::floatRoundingRms(input.positions));
  EncodeReport report;
  auto file = encodeBundle(detected(input), {}, {}, &report);
  REQUIRE(file.ok());
  CHECK_THAT(report.precision, Catch::Contains("the input's float32 precision"));
  const double full = psnr(input, decodedWhole(*file));
  INFO("float32 precision " << floatPsnr << " dB, full stream " << full << " dB");
  CHECK(floatPsnr > 140);
  CHECK(full > floatPsnr - 3);
  // The step of before (2^-16 of the diagonal) stopped far short of it.
  EncodeOptions fixed;
  fixed.relativeStep = 1.0 / (1 << 16);
  auto coarse = encodeBundle(detected(input), fixed);
  REQUIRE(coarse.ok());
  CHECK(psnr(input, decodedWhole(*coarse)) < full - 20);
}

TEST_CASE("precision: a named full-stream PSNR is reached, and not far passed", "[bundle][codec]") {
  const TriMesh input = bumpySphere(4);
  for (const double target : {70.0, 90.0, 110.0}) {
    EncodeOptions options;
    options.fullPsnr = target;
    EncodeReport report;
    auto file = encodeBundle(detected(input), options, {}, &report);
    REQUIRE(file.ok());
    const double full = psnr(input, decodedWhole(*file));
    INFO(target << " dB asked: " << full << " dB, " << report.precision);
    CHECK(full >= target);
    CHECK(full < target + 8);
  }
}

TEST_CASE("precision: a remeshed mesh's full stream ends within 0.5 dB of the remesh", "[bundle][codec]") {
  const TriMesh input = bumpyUvSphere();
  RemeshReport remeshed;
  auto sr = remesh(input, RemeshOptions{}, &remeshed);
  REQUIRE(sr.ok());
  EncodeSource source;
  source.reference = &input;
  source.inputVertices = uint32_t(input.positions.size());
  source.inputFaces = uint32_t(input.triangles.size());
  source.hasRemesh = true;
  source.remeshRms = remeshed.distance.rms;
  EncodeOptions options;
  options.exact = ExactTail::kNever;
  EncodeReport report;
  auto file = encodeBundle(*sr, options, source, &report);
  REQUIRE(file.ok());
  CHECK_THAT(report.precision, Catch::Contains("within 0.5 dB of the remesh's"));
  const double full = psnr(input, decodedWhole(*file));
  INFO("remesh " << remeshed.distance.psnr << " dB, full stream " << full << " dB, " << report.precision);
  CHECK(full > remeshed.distance.psnr - 0.5);
  // A step four times finer buys almost nothing against the input, for many more bytes.
  options.relativeStep =
      encode::choosePrecision(*sr, EncodeOptions{}, source).step / boundingBox(sr->positions).diagonal() / 4;
  EncodeReport finerReport;
  auto finer = encodeBundle(*sr, options, source, &finerReport);
  REQUIRE(finer.ok());
  CHECK(finerReport.fullStreamBytes > report.fullStreamBytes * 5 / 4);
  CHECK(psnr(input, decodedWhole(*finer)) < full + 0.5);
}

TEST_CASE("precision: a step finer than the coder's range is raised, with a note", "[bundle][codec]") {
  EncodeOptions options;
  options.relativeStep = 1e-12;
  EncodeReport report;
  auto file = encodeBundle(detected(bumpySphere(3)), options, {}, &report);
  REQUIRE(file.ok());
  REQUIRE_FALSE(report.notes.empty());
  CHECK_THAT(report.notes.back(), Catch::StartsWith("step raised"));
  CHECK(decodeBundleFile(*file).ok());
}
