// Conformal one-ring flattening and the points it carries through decimation
// (parametrization.h), after MAPS (Lee et al. 1998).
#include "remesh/parametrization.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/constants.h"

namespace patchwave::remeshing {

namespace {

double angleAt(const Vec3& centre, const Vec3& a, const Vec3& b) {
  const Vec3 u = a - centre, w = b - centre;
  const double nu = u.norm(), nw = w.norm();
  if (!(nu > 0 && nw > 0)) return 0;
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

double cross2(const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// Barycentric coordinates of x in triangle (a, b, c) of the plane.
std::array<double, 3> barycentric2(const std::array<double, 2>& x, const std::array<double, 2>& a,
                                   const std::array<double, 2>& b, const std::array<double, 2>& c) {
  const double area = cross2(a, b, c);
  if (!(std::abs(area) > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double wa = cross2(x, b, c) / area, wb = cross2(a, x, c) / area;
  return {wa, wb, 1 - wa - wb};
}

}  // namespace

FlatRing flattenRing(uint32_t u, const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                     const std::vector<uint32_t>& facesOfU) {
  FlatRing r;
  // Each face (u, x, y) turns from x to y around u.
  std::unordered_map<uint32_t, std::pair<uint32_t, uint32_t>> next;  // x -> (y, face)
  std::unordered_map<uint32_t, uint8_t> isTarget;
  for (const uint32_t f : facesOfU) {
    const Triangle& t = faces[f];
    const int k = t[0] == u ? 0 : t[1] == u ? 1 : 2;
    const uint32_t x = t[(k + 1) % 3], y = t[(k + 2) % 3];
    if (!next.emplace(x, std::make_pair(y, f)).second) return r;  // not a fan
    isTarget[y] = 1;
  }
  uint32_t start = faces[facesOfU[0]][0] == u ? faces[facesOfU[0]][1] : faces[facesOfU[0]][0];
  for (const auto& [x, yf] : next)
    if (!isTarget.count(x)) start = x, r.closed = false;
  if (r.closed) start = next.begin()->first;
  r.ring.push_back(start);
  for (uint32_t x = start;;) {
    auto it = next.find(x);
    if (it == next.end()) break;
    r.faces.push_back(it->second.second);
    x = it->second.first;
    if (x == start) break;
    r.ring.push_back(x);
    if (r.ring.size() > facesOfU.size() + 1) return r;
  }
  if (r.faces.size() != facesOfU.size()) return r;
  // Angles at u, scaled to a full (half on the boundary) turn; radii to the same power.
  const Vec3& c = positions[u];
  const size_t k = r.ring.size();
  std::vector<double> theta(r.faces.size());
  double total = 0;
  for (size_t i = 0; i < r.faces.size(); ++i)
    total += theta[i] = angleAt(c, positions[r.ring[i]], positions[r.ring[(i + 1) % k]]);
  if (!(total > 0)) return r;
  const double a = (r.closed ? 2 * kPi : kPi) / total;
  double phi = 0;
  r.flat.resize(k);
  for (size_t i = 0; i < k; ++i) {
    const double radius = std::pow((positions[r.ring[i]] - c).norm(), a);
    r.flat[i] = {radius * std::cos(phi), radius * std::sin(phi)};
    if (i < theta.size()) phi += a * theta[i];
  }
  r.valid = true;
  return r;
}

bool flatFanValid(const FlatRing& r, uint32_t v) {
  if (!r.valid) return false;
  const size_t k = r.ring.size();
  const size_t m = size_t(std::find(r.ring.begin(), r.ring.end(), v) - r.ring.begin());
  if (m == k) return false;
  for (size_t i = 0; i < r.faces.size(); ++i) {
    const size_t j = (i + 1) % k;
    if (i == m || j == m) continue;  // a face with v goes
    if (!(cross2(r.flat[m], r.flat[i], r.flat[j]) > 0)) return false;
  }
  return true;
}

// The points of u's faces (and u) at their flattened places, each located in the new fan
// around v. Each face's flattened corners are looked up once, not once a point.
template <class Visit>
void Parametrization::mapCollapse(uint32_t u, uint32_t v, const FlatRing& r, const std::vector<Triangle>& faces,
                                  Visit&& visit) const {
  using Flat = std::array<double, 2>;
  auto flatOf = [&](uint32_t x) {
    if (x == u) return Flat{0.0, 0.0};
    const size_t i = size_t(std::find(r.ring.begin(), r.ring.end(), x) - r.ring.begin());
    return i < r.flat.size() ? r.flat[i] : Flat{0.0, 0.0};
  };
  auto cornersOf = [&](const Triangle& t, bool moved) {
    std::array<Flat, 3> c;
    for (int k = 0; k < 3; ++k) c[k] = flatOf(moved && t[k] == u ? v : t[k]);
    return c;
  };
  // The faces that stay, as they will be (u replaced by v).
  std::vector<uint32_t> kept;
  std::vector<std::array<Flat, 3>> keptCorners;
  for (const uint32_t f : r.faces)
    if (std::find(faces[f].begin(), faces[f].end(), v) == faces[f].end()) {
      kept.push_back(f);
      keptCorners.push_back(cornersOf(faces[f], true));
    }
  if (kept.empty()) return;
  auto place = [&](uint32_t point, const Flat& at) {
    uint32_t bestFace = kept[0];
    std::array<double, 3> best{};
    double bestScore = -1e300;
    for (size_t i = 0; i < kept.size(); ++i) {
      const std::array<Flat, 3>& c = keptCorners[i];
      const std::array<double, 3> w = barycentric2(at, c[0], c[1], c[2]);
      const double score = std::min({w[0], w[1], w[2]});
      if (score > bestScore) bestScore = score, best = w, bestFace = kept[i];
    }
    // Outside every face (a ring the fan does not quite cover): the nearest, clamped.
    for (double& w : best) w = std::max(0.0, w);
    const double sum = best[0] + best[1] + best[2];
    visit(point, bestFace, std::array<double, 3>{best[0] / sum, best[1] / sum, best[2] / sum});
  };
  place(u, {0.0, 0.0});
  for (const uint32_t f : r.faces) {
    if (f >= pointsIn_.size() || pointsIn_[f].empty()) continue;
    const std::array<Flat, 3> c = cornersOf(faces[f], false);
    for (const uint32_t p : pointsIn_[f]) {
      const SurfacePoint& s = point_[p];
      const double w[3] = {s.b[0], s.b[1], 1 - s.b[0] - s.b[1]};
      Flat x{0, 0};
      for (int k = 0; k < 3; ++k) {
        x[0] += w[k] * c[k][0];
        x[1] += w[k] * c[k][1];
      }
      place(p, x);
    }
  }
}

void Parametrization::collapse(uint32_t u, uint32_t v, const FlatRing& r, const std::vector<Triangle>& faces) {
  if (pointsIn_.size() < faces.size()) pointsIn_.resize(faces.size());
  std::vector<std::pair<uint32_t, SurfacePoint>> placed;
  mapCollapse(u, v, r, faces, [&](uint32_t p, uint32_t f, const std::array<double, 3>& w) {
    placed.push_back({p, SurfacePoint{f, {w[0], w[1]}}});
  });
  if (placed.empty()) return;  // no face kept: the points stay where they were
  for (const uint32_t f : r.faces) pointsIn_[f].clear();
  for (const auto& [p, s] : placed) {
    point_[p] = s;
    pointsIn_[s.face].push_back(p);
  }
}

double Parametrization::collapseError(uint32_t u, uint32_t v, const FlatRing& r, const std::vector<Triangle>& faces,
                                      const std::vector<Vec3>& positions) const {
  double worst = 0;
  mapCollapse(u, v, r, faces, [&](uint32_t p, uint32_t f, const std::array<double, 3>& w) {
    const Triangle& t = faces[f];
    Vec3 x = Vec3::Zero();
    for (int c = 0; c < 3; ++c) x += w[c] * positions[t[c] == u ? v : t[c]];
    worst = std::max(worst, (x - positions[p]).squaredNorm());
  });
  return worst;
}

namespace {

TriMesh mappedMesh(const TriMesh& input, const std::vector<SurfacePoint>& place, const std::vector<Vec3>& basePositions,
                   const std::vector<Triangle>& baseFaces) {
  TriMesh m;
  m.triangles = input.triangles;
  m.positions.resize(input.positions.size(), Vec3::Zero());
  for (size_t i = 0; i < place.size() && i < m.positions.size(); ++i)
    if (place[i].face != kNone) m.positions[i] = place[i].on(basePositions, baseFaces[place[i].face]);
  return m;
}

}  // namespace

InputByParameter::InputByParameter(const TriMesh& input, const std::vector<SurfacePoint>& place,
                                   const std::vector<Vec3>& basePositions, const std::vector<Triangle>& baseFaces)
    : input_(input), mapped_(mappedMesh(input, place, basePositions, baseFaces)), bvh_(mapped_) {}

std::array<double, 3> barycentric3(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0)) return {1, 0, 0};
  const double wa = (c - b).cross(p - b).dot(n) / n2, wb = (a - c).cross(p - c).dot(n) / n2;
  return {wa, wb, 1 - wa - wb};
}

Vec3 InputByParameter::parameterOf(uint32_t f, const Vec3& x) const {
  const Triangle& t = input_.triangles[f];
  const std::array<double, 3> w =
      barycentric3(x, input_.positions[t[0]], input_.positions[t[1]], input_.positions[t[2]]);
  return w[0] * mapped_.positions[t[0]] + w[1] * mapped_.positions[t[1]] + w[2] * mapped_.positions[t[2]];
}

Vec3 InputByParameter::at(const Vec3& q, uint32_t* hint) const {
  const metric::NearestHit hit = bvh_.nearest(q, hint ? *hint : kNone);
  if (hit.face == kNone) return q;
  if (hint) *hint = hit.face;
  const Triangle& t = mapped_.triangles[hit.face];
  const std::array<double, 3> w =
      barycentric3(hit.point, mapped_.positions[t[0]], mapped_.positions[t[1]], mapped_.positions[t[2]]);
  return w[0] * input_.positions[t[0]] + w[1] * input_.positions[t[1]] + w[2] * input_.positions[t[2]];
}

}  // namespace patchwave::remeshing
