// How the detail energy splits between the normal and the tangent plane, per level: a
// remesh whose details lie along the normal costs about one scalar per vertex to code.
#include <cmath>

#include "wavelet/transform.h"
#include "wavelet_internal.h"

namespace patchwave {
namespace {

double rmsOf(double energy, size_t count) { return count ? std::sqrt(energy / double(count)) : 0.0; }

void add(DetailEnergy* e, const Vec3& c) {
  ++e->count;
  e->normal += c.x() * c.x();
  e->tangent += c.y() * c.y();
  e->bitangent += c.z() * c.z();
}

void addInto(DetailEnergy* total, const DetailEnergy& part) {
  total->count += part.count;
  total->normal += part.normal;
  total->tangent += part.tangent;
  total->bitangent += part.bitangent;
}

}  // namespace

double DetailEnergy::rmsNormal() const { return rmsOf(normal, count); }
double DetailEnergy::rmsTangent() const { return rmsOf(tangent, count); }
double DetailEnergy::rmsBitangent() const { return rmsOf(bitangent, count); }
double DetailEnergy::rms() const { return rmsOf(total(), count); }

DetailStatistics detailStatistics(const Hierarchy& h, const std::vector<Vec3>& localDetails) {
  DetailStatistics stats;
  for (int j = 0; j < h.levels(); ++j) {
    const size_t offset = detailOffset(h, j);
    if (offset + h.edgeCount(j) > localDetails.size()) break;
    DetailEnergy level;
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) add(&level, localDetails[offset + e]);
    addInto(&stats.overall, level);
    stats.levels.push_back(level);
  }
  return stats;
}

DetailStatistics detailStatistics(const Hierarchy& h, const std::vector<Vec3>& positions,
                                  const std::vector<Vec3>& details, const WaveletOptions& options) {
  if (options.localFrame) return detailStatistics(h, details);
  if (positions.size() < h.vertexCount(h.levels())) return {};  // no frames to project on
  std::vector<Vec3> local(details.size());
  for (int j = 0; j < h.levels(); ++j) {
    const size_t offset = detailOffset(h, j);
    if (offset + h.edgeCount(j) > details.size()) break;
    for (uint32_t e = 0; e < h.edgeCount(j); ++e)
      local[offset + e] = toFrame(localFrame(h, j, e, positions.data()), details[offset + e]);
  }
  return detailStatistics(h, local);
}

}  // namespace patchwave
