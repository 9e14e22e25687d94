// The index's shared value codes (index_format.h): what a reader decodes from each code,
// and the seam boxes and cones implied by their patches'.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "bundle/index_format.h"
#include "coding/range_coder.h"
#include "core/byte_io.h"
#include "core/crc32.h"
#include "core/message.h"
#include "core/trig.h"

namespace patchwave {

std::string BundleIndex::streamName(uint32_t s) const {
  return s < patches.size() ? str("patch ", s) : str("seam ", s - patches.size());
}

namespace index_format {

Status indexError(size_t at, std::initializer_list<MessagePiece> what) {
  return FormatError(str("bundle index: byte ", kBundleHeaderSize + at, ": ", joinMessage(what)));
}

// Bits of a patch id: ceil(log2(patchCount)), 0 when there is one patch.
uint8_t patchIdBits(uint32_t patchCount) {
  uint8_t bits = 0;
  while (bits < 32 && (uint64_t(1) << bits) < patchCount) ++bits;
  return bits;
}

float floatDown(double d) {
  float f = float(d);
  if (double(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float floatUp(double d) {
  float f = float(d);
  if (double(f) < d) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}
double boxCoordinate(double lo, double hi, int code) { return lo + (hi - lo) * double(code) / kBoxSteps; }
float boxLow(double lo, double hi, int code) { return floatDown(boxCoordinate(lo, hi, code)); }
float boxHigh(double lo, double hi, int code) { return floatUp(boxCoordinate(lo, hi, code)); }

std::array<double, 3> octahedralAxis(uint8_t u, uint8_t v) {
  double x = double(u) / 127.5 - 1, y = double(v) / 127.5 - 1;
  const double z = 1 - std::abs(x) - std::abs(y);
  if (z < 0) {
    const double fx = (1 - std::abs(y)) * (x < 0 ? -1 : 1), fy = (1 - std::abs(x)) * (y < 0 ? -1 : 1);
    x = fx;
    y = fy;
  }
  const double n = std::sqrt(x * x + y * y + z * z);
  return {x / n, y / n, z / n};
}

float coneCosOf(uint8_t angle) {
  if (angle >= kAngleSteps) return -1;
  return floatDown(cosTwoPiFraction(angle, 2 * kAngleSteps));  // cos(angle pi / steps)
}

float rmsOfCode(uint32_t c) {
  if (c == 0) return 0;
  const uint32_t e = (c - 1) / kRmsMantissa, m = (c - 1) % kRmsMantissa;
  return std::ldexp(float(kRmsMantissa + m), int(e) - 69);
}

float boundOfSteps(uint32_t rmsCode, uint32_t steps) {
  return rmsOfCode(uint32_t(std::min<uint64_t>(kMaxRmsCode, uint64_t(rmsCode) + uint64_t(steps) * kBoundStep)));
}

const ChunkRecord& chunkOf(const BundleIndex& index, uint32_t s) {
  static const ChunkRecord none{};
  return 1 + s < index.chunks.size() ? index.chunks[1 + s] : none;
}

// The cone a reader decodes from a record's codes.
void decodedCone(const ConeCodes& c, std::array<float, 3>* axis, float* cosine) {
  const auto a = octahedralAxis(c.u, c.v);
  for (int k = 0; k < 3; ++k) (*axis)[k] = float(a[k]);
  *cosine = coneCosOf(c.angle);
}

// Angle between two directions (not necessarily unit), 0 to pi.
double angleBetween(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  const double na = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]),
               nb = std::sqrt(double(b[0]) * b[0] + double(b[1]) * b[1] + double(b[2]) * b[2]);
  if (!(na > 0) || !(nb > 0)) return kPi;
  const double d = (double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2]) / (na * nb);
  return std::acos(std::clamp(d, -1.0, 1.0));
}
double halfAngle(float cosine) { return std::acos(std::clamp(double(cosine), -1.0, 1.0)); }

}  // namespace index_format

using namespace index_format;

void setUnionBox(const StreamRecord& a, const StreamRecord& b, StreamRecord* seam) {
  for (int k = 0; k < 3; ++k) {
    seam->boxMin[k] = std::min(a.boxMin[k], b.boxMin[k]);
    seam->boxMax[k] = std::max(a.boxMax[k], b.boxMax[k]);
  }
}

void setUnionCone(const StreamRecord& a, const StreamRecord& b, StreamRecord* seam) {
  // The smallest cone holding both: from a's far side to b's, widened by 2e-5 rad so that
  // rounding to floats keeps it holding them.
  const double ta = halfAngle(a.coneCos), tb = halfAngle(b.coneCos), phi = angleBetween(a.coneAxis, b.coneAxis);
  const StreamRecord* wide = ta >= tb ? &a : &b;
  double angle = 0;
  std::array<double, 3> axis{};
  if (a.coneCos <= -1 || b.coneCos <= -1 || phi >= kPi) {
    angle = kPi;
  } else if (phi + std::min(ta, tb) <= std::max(ta, tb)) {
    angle = std::max(ta, tb);  // one holds the other
    for (int k = 0; k < 3; ++k) axis[k] = wide->coneAxis[k];
  } else {
    angle = (phi + ta + tb) / 2;
    // a's axis turned towards b's by angle - ta, in their plane.
    std::array<double, 3> u{}, v{};
    double nu = 0, nv = 0;
    for (int k = 0; k < 3; ++k) {
      u[k] = a.coneAxis[k];
      nu += u[k] * u[k];
    }
    nu = std::sqrt(nu);
    for (double& x : u) x /= nu;
    double d = 0;
    for (int k = 0; k < 3; ++k) d += u[k] * b.coneAxis[k];
    for (int k = 0; k < 3; ++k) {
      v[k] = b.coneAxis[k] - d * u[k];
      nv += v[k] * v[k];
    }
    nv = std::sqrt(nv);
    const double t = angle - ta;
    for (int k = 0; k < 3; ++k) axis[k] = nv > 0 ? u[k] * cosine(t) + v[k] / nv * sine(t) : u[k];
  }
  angle += 2e-5;
  if (angle >= kPi) {
    seam->coneAxis = {0, 0, 1};
    seam->coneCos = -1;
    return;
  }
  for (int k = 0; k < 3; ++k) seam->coneAxis[k] = float(axis[k]);
  seam->coneCos = floatDown(cosine(angle));
}

std::vector<uint32_t> doublingTruncationBytes(uint64_t length) {
  const uint32_t end = uint32_t(std::min<uint64_t>(length, UINT32_MAX));
  std::vector<uint32_t> out{0};
  for (uint64_t b = 16; b < end; b *= 2) out.push_back(uint32_t(b));
  if (end > 0) out.push_back(end);
  return out;
}

}  // namespace patchwave
