// Local frames of odd vertices, from the coarser level's positions, which the decoder
// has before it needs the frame.
#include <cmath>

#include "wavelet/transform.h"
#include "wavelet_internal.h"

namespace patchwave {
namespace wavelet_detail {
namespace {

// Below these squared lengths a direction is numerical noise: the fallbacks take over.
// Compared against unit-scale quantities (sums of unit vectors), so absolute.
constexpr double kTinyNormalSquared = 1e-20;
constexpr double kTinyCrossSquared = 1e-300;

// Unit normal of triangle (x, y, z), or false if it is degenerate.
bool unitNormal(const Vec3& x, const Vec3& y, const Vec3& z, Vec3* out) {
  const Vec3 n = cross3(y - x, z - x);
  const double n2 = squaredNorm3(n);
  if (!(n2 > kTinyCrossSquared) || !std::isfinite(n2)) return false;
  *out = n * (1.0 / std::sqrt(n2));  // one division, not three: frames were a sixth of decoding
  return true;
}

}  // namespace

Frame frameFromStencil(const OddStencil& s, const Vec3* p) { return frameFromCorners(s.a, s.b, s.c, s.d, p); }

Frame frameFromCorners(uint32_t va, uint32_t vb, uint32_t vc, uint32_t vd, const Vec3* p) {
  const Vec3& a = p[va];
  const Vec3& b = p[vb];
  Vec3 n0, n1;
  const bool have0 = unitNormal(a, b, p[vc], &n0);                 // face (a, b, c)
  const bool have1 = vd != kNone && unitNormal(b, a, p[vd], &n1);  // face (b, a, d)
  Vec3 normal = Vec3::UnitZ();
  if (have0 && have1) {
    const Vec3 sum = n0 + n1;
    const double s2 = squaredNorm3(sum);
    normal = s2 > kTinyNormalSquared ? Vec3(sum * (1.0 / std::sqrt(s2))) : n0;  // folded flat: face[0]
  } else if (have0) {
    normal = n0;
  } else if (have1) {
    normal = n1;
  }

  return frameFromNormal(normal, a, b);
}

Frame frameFromNormal(const Vec3& normal, const Vec3& a, const Vec3& b) {
  // Tangent: the edge direction without its normal part.
  const Vec3 edge = b - a;
  Vec3 tangent = edge - dot3(normal, edge) * normal;
  double t2 = squaredNorm3(tangent);
  if (!(t2 > 1e-20 * squaredNorm3(edge)) || !(t2 > 0)) {
    // The global axis least aligned with the normal (first wins a tie).
    const double ax = std::abs(normal.x()), ay = std::abs(normal.y()), az = std::abs(normal.z());
    const Vec3 axis = ax <= ay && ax <= az ? Vec3::UnitX() : ay <= az ? Vec3::UnitY() : Vec3::UnitZ();
    tangent = axis - dot3(normal, axis) * normal;
    t2 = squaredNorm3(tangent);
  }
  tangent *= 1.0 / std::sqrt(t2);
  return {normal, tangent, cross3(normal, tangent)};
}

}  // namespace wavelet_detail

Frame localFrame(const Hierarchy& h, int level, uint32_t edge, const Vec3* positions) {
  return wavelet_detail::frameFromStencil(h.stencil(level, edge), positions);
}

Vec3 toFrame(const Frame& f, const Vec3& v) {
  using wavelet_detail::dot3;
  return Vec3(dot3(f.normal, v), dot3(f.tangent, v), dot3(f.bitangent, v));
}

Vec3 fromFrame(const Frame& f, const Vec3& c) {
  // Fixed order: normal part, then tangent, then bitangent.
  return Vec3(f.normal.x() * c.x() + f.tangent.x() * c.y() + f.bitangent.x() * c.z(),
              f.normal.y() * c.x() + f.tangent.y() * c.y() + f.bitangent.y() * c.z(),
              f.normal.z() * c.x() + f.tangent.z() * c.y() + f.bitangent.z() * c.z());
}

}  // namespace patchwave
