#include "support/test_meshes.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

#include <unistd.h>

namespace patchwave::test {

using Vec2 = Eigen::Vector2d;

TriMesh icosahedron() {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriMesh m;
  const double p[12][3] = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& q : p) m.positions.push_back(Vec3(q[0], q[1], q[2]).normalized());
  m.triangles = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  return m;
}

TriMesh touchingIcosahedra(double gap) {
  TriMesh two = icosahedron();
  const Vec3 offset = two.positions[3] - two.positions[0] + Vec3(gap, 0, 0);
  for (uint32_t v = 0; v < 12; ++v) two.positions.push_back(two.positions[v] + offset);
  for (uint32_t f = 0; f < 20; ++f) {
    const Triangle t = two.triangles[f];
    two.triangles.push_back({t[0] + 12, t[1] + 12, t[2] + 12});
  }
  return two;
}

TriMesh cube(double s) {
  TriMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back(Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * s);
  // Two triangles per side, wound counter-clockwise seen from outside.
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

TriMesh irregularBox(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-1.0 / 3, 1.0 / 3);
  TriMesh m;
  std::map<std::array<int, 3>, uint32_t> vertexAt;  // lattice point -> vertex
  auto vertex = [&](std::array<int, 3> c) {
    auto [it, added] = vertexAt.emplace(c, uint32_t(m.positions.size()));
    if (added) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = (c[k] + ((c[k] > 0 && c[k] < n) ? jitter(rng) : 0.0)) / n;
      m.positions.push_back(p);
    }
    return it->second;
  };
  // Each side: the axis it faces, at 0 or n, and its two in-plane axes ordered so that
  // the faces wind counter-clockwise seen from outside.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side * n, c[u] = i + di, c[v] = j + dj;
            return vertex(c);
          };
          const uint32_t a = at(0, 0), b = at(1, 0), c = at(1, 1), d = at(0, 1);
          std::array<Triangle, 2> t = (rng() & 1) ? std::array<Triangle, 2>{{{a, b, c}, {a, c, d}}}
                                                  : std::array<Triangle, 2>{{{a, b, d}, {b, c, d}}};
          for (Triangle& f : t) {
            if (side == 0) std::swap(f[1], f[2]);
            m.triangles.push_back(f);
          }
        }
    }
  return m;
}

TriMesh filletedBlock(double spacing) {
  constexpr double W = 2, H = 1, D = 0.8, r = 0.4;
  // The cross-section, counter-clockwise from (0, 0): straight sides sampled at about
  // `spacing`, the quarter arc at about the same.
  std::vector<Vec2> section;
  auto line = [&](Vec2 a, Vec2 b) {
    const int steps = std::max(1, int(std::lround((b - a).norm() / spacing)));
    for (int i = 0; i < steps; ++i) section.push_back(a + (b - a) * (double(i) / steps));
  };
  line({0, 0}, {W, 0});
  line({W, 0}, {W, H - r});
  const int arcSteps = std::max(2, int(std::lround(M_PI / 2 * r / spacing)));
  for (int i = 0; i < arcSteps; ++i) {
    const double a = M_PI / 2 * i / arcSteps;
    section.push_back(Vec2(W - r + r * std::cos(a), H - r + r * std::sin(a)));
  }
  line({W - r, H}, {0, H});
  line({0, H}, {0, 0});
  const uint32_t m0 = uint32_t(section.size());
  const int layers = std::max(1, int(std::lround(D / spacing)));
  // Caps: rings of the section shrunk towards its centre (convex), then the centre.
  Vec2 centre = Vec2::Zero();
  for (const Vec2& p : section) centre += p;
  centre /= double(m0);
  const int rings = std::max(2, int(std::lround(0.5 * H / spacing)));
  TriMesh m;
  for (int z = 0; z <= layers; ++z)
    for (const Vec2& p : section) m.positions.push_back(Vec3(p.x(), p.y(), D * z / layers));
  auto side = [&](int z, uint32_t i) { return uint32_t(z * m0 + i % m0); };
  for (int z = 0; z < layers; ++z)
    for (uint32_t i = 0; i < m0; ++i) {
      const uint32_t a = side(z, i), b = side(z, i + 1), c = side(z + 1, i + 1), d = side(z + 1, i);
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  for (int cap = 0; cap < 2; ++cap) {
    const double z = cap ? D : 0;
    const uint32_t first = uint32_t(m.positions.size());
    for (int k = 1; k < rings; ++k)
      for (const Vec2& p : section) {
        const Vec2 q = centre + (p - centre) * (1.0 - double(k) / rings);
        m.positions.push_back(Vec3(q.x(), q.y(), z));
      }
    const uint32_t middle = uint32_t(m.positions.size());
    m.positions.push_back(Vec3(centre.x(), centre.y(), z));
    auto ring = [&](int k, uint32_t i) { return k == 0 ? side(cap ? layers : 0, i) : first + (k - 1) * m0 + i % m0; };
    auto add = [&](Triangle t) {
      if (!cap) std::swap(t[1], t[2]);  // the bottom faces down
      m.triangles.push_back(t);
    };
    for (int k = 0; k + 1 < rings; ++k)
      for (uint32_t i = 0; i < m0; ++i) {
        add({ring(k, i), ring(k, i + 1), ring(k + 1, i + 1)});
        add({ring(k, i), ring(k + 1, i + 1), ring(k + 1, i)});
      }
    for (uint32_t i = 0; i < m0; ++i) add({ring(rings - 1, i), ring(rings - 1, i + 1), middle});
  }
  return m;
}

TriMesh uvSphere(int rings, int segments) {
  TriMesh m;
  m.positions.push_back(Vec3(0, 0, 1));
  for (int r = 1; r < rings; ++r) {
    const double th = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double ph = 2 * M_PI * s / segments;
      m.positions.push_back(Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  }
  m.positions.push_back(Vec3(0, 0, -1));
  const uint32_t south = m.positions.size() - 1;
  auto at = [&](int r, int s) { return uint32_t(1 + (r - 1) * segments + (s % segments)); };
  for (int s = 0; s < segments; ++s) m.triangles.push_back({0, at(1, s), at(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      m.triangles.push_back({at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      m.triangles.push_back({at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
  for (int s = 0; s < segments; ++s) m.triangles.push_back({south, at(rings - 1, s + 1), at(rings - 1, s)});
  return m;
}

TriMesh torus(int nu, int nv, double R, double r) {
  TriMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      m.positions.push_back(
          Vec3((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)));
    }
  auto at = [&](int i, int j) { return uint32_t((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

TriMesh cylinder(int nu, int nv) {
  TriMesh m;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double u = 2 * M_PI * i / nu;
      m.positions.push_back(Vec3(std::cos(u), std::sin(u), double(j) / nv));
    }
  auto at = [&](int i, int j) { return uint32_t(j * nu + (i % nu)); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

TriMesh grid(int n) {
  TriMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back(Vec3(double(i) / n, double(j) / n, 0));
  auto at = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

TriMesh midpointSubdivide(const TriMesh& mesh, int levels) {
  TriMesh m = mesh;
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto odd = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const uint32_t id = m.positions.size();
      m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      mid.emplace(key, id);
      return id;
    };
    std::vector<Triangle> next;
    next.reserve(m.triangles.size() * 4);
    for (const Triangle& t : m.triangles) {
      const uint32_t ab = odd(t[0], t[1]), bc = odd(t[1], t[2]), ca = odd(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  return m;
}

TriMesh shuffled(const TriMesh& mesh, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint32_t> perm(mesh.positions.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  TriMesh out;
  out.positions.resize(mesh.positions.size());
  for (size_t i = 0; i < perm.size(); ++i) out.positions[perm[i]] = mesh.positions[i];
  out.triangles = mesh.triangles;
  for (Triangle& t : out.triangles) {
    for (uint32_t& v : t) v = perm[v];
    std::rotate(t.begin(), t.begin() + rng() % 3, t.end());
  }
  std::shuffle(out.triangles.begin(), out.triangles.end(), rng);
  return out;
}

namespace {

// One folder per process (ctest runs test cases as processes, several at once), removed
// with everything in it when the process exits normally.
struct TempFolder {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("patchwave-tests-" + std::to_string(::getpid()));
  TempFolder() { std::filesystem::create_directories(path); }
  ~TempFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

}  // namespace

std::string writeTempFile(const std::string& name, const std::string& bytes) {
  static TempFolder folder;
  const auto& dir = folder.path;
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), bytes.size());
  if (!out) throw std::runtime_error("cannot write " + path);
  return path;
}

}  // namespace patchwave::test
