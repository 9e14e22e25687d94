// Stage 4: the streams' error estimates (per truncation point, from the coder) scaled by
// surface distances measured at a few budgets, the tables and fetch order that follow
// from them, as readers derive them, and each point's bound on the displacement still
// missing, measured on decodes cut at every doubling point.
#include <algorithm>
#include <cmath>
#include <optional>

#include "encode/stages.h"
#include "patchwave/metric.h"

namespace patchwave::encode {
namespace {

constexpr int kCalibrationPoints = 6;
// Finest faces a calibration measure takes, at most: a larger surface is measured on a
// spread subset of its base faces (every k-th, with all their descendants), which holds
// a share of every stream's error as the whole does.
constexpr size_t kCalibrationFaces = size_t(1) << 18;

// The faces of the finest level that descend from every `stride`-th base face (faces of
// level j descend from base face f >> 2j), over only the vertices they use.
class FaceSubset {
 public:
  FaceSubset(const std::vector<Triangle>& faces, int levels, size_t stride) {
    std::vector<uint32_t> map;
    for (size_t f = 0; f < faces.size(); ++f) {
      if ((f >> (2 * levels)) % stride != 0) continue;
      Triangle t = faces[f];
      for (uint32_t& v : t) {
        if (v >= map.size()) map.resize(size_t(v) + 1, kNone);
        if (map[v] == kNone) map[v] = uint32_t(vertices_.size()), vertices_.push_back(v);
        v = map[v];
      }
      triangles_.push_back(t);
    }
  }
  TriMesh of(const std::vector<Vec3>& positions) const {
    TriMesh m;
    m.triangles = triangles_;
    m.positions.reserve(vertices_.size());
    for (const uint32_t v : vertices_) m.positions.push_back(positions[v]);
    return m;
  }

 private:
  std::vector<uint32_t> vertices_;  // subset vertex -> vertex
  std::vector<Triangle> triangles_;
};

// Estimated error of a stream given its first `bytes` bytes: between two of its points,
// interpolated in bytes (a pass decoded in part has lowered the error in part).
double errorAt(const std::vector<TruncationPoint>& points, uint64_t bytes) {
  if (bytes <= points.front().bytes) return points.front().error;
  for (size_t i = 1; i < points.size(); ++i) {
    if (points[i].bytes < bytes) continue;
    const TruncationPoint &a = points[i - 1], &b = points[i];
    const double t = b.bytes > a.bytes ? double(bytes - a.bytes) / double(b.bytes - a.bytes) : 1.0;
    return a.error + (b.error - a.error) * t;
  }
  return points.back().error;
}

}  // namespace

StatusOr<TriMesh> decodeGrants(const CodedBase& base, const StreamCoding& coding, const std::vector<uint64_t>& grant) {
  const Hierarchy& h = base.hierarchy;
  std::vector<Vec3> details(coefficientCount(h), Vec3::Zero());
  for (size_t s = 0; s < coding.streams.size(); ++s) {
    if (grant[s] == 0) continue;
    const CodedStream& stream = coding.streams[s];
    auto decoder = ZerotreeDecoder::create(*stream.tree, stream.header);
    if (!decoder.ok()) return decoder.status();
    PW_RETURN_IF_ERROR(decoder->feed(stream.stream.bytes.data(), size_t(grant[s])));
    if (grant[s] == stream.stream.bytes.size()) PW_RETURN_IF_ERROR(decoder->finish());
    decoder->view().scatter(stream.params, &details);
  }
  const std::vector<Vec3> basePositions(base.positions.begin(), base.positions.begin() + base.baseVertexCount());
  TriMesh m;
  m.positions = synthesizePatches(h, *coding.layout, basePositions, details, coding.filters);
  m.triangles = h.faces(h.levels());
  return m;
}

double RateModel::totalError(const std::vector<uint64_t>& grant) const {
  double e = 0;
  for (size_t s = 0; s < coding_->streams.size(); ++s) e += errorAt(coding_->streams[s].stream.points, grant[s]);
  return e;
}

double RateModel::rms(double budget, double error) const {
  if (bytes_.empty()) return std::sqrt(error);
  size_t i = 0;
  while (i + 1 < bytes_.size() && bytes_[i + 1] <= budget) ++i;
  double r = ratio_[i];
  if (i + 1 < bytes_.size() && budget > bytes_[i]) {  // interpolate in log-log
    const double t = std::log(budget / bytes_[i]) / std::log(bytes_[i + 1] / bytes_[i]);
    r = std::exp(std::log(ratio_[i]) * (1 - t) + std::log(ratio_[i + 1]) * t);
  }
  return std::sqrt(std::max(0.0, r * error));
}

std::vector<TruncationRecord> RateModel::table(uint32_t s, uint64_t cut, uint64_t budget) const {
  const auto& points = coding_->streams[s].stream.points;
  std::vector<TruncationRecord> t;
  for (const uint32_t bytes : doublingTruncationBytes(cut)) {
    const float stored = storedRmsError(rms(double(budget), errorAt(points, bytes)));
    t.push_back({bytes, t.empty() ? stored : std::min(stored, t.back().rmsError), 0});
  }
  // The bounds measured at the whole stream's points (a cut stream's points before its
  // cut are the whole stream's); the cut itself lacks nothing.
  for (size_t i = 0; i + 1 < t.size(); ++i)
    t[i].maxError = s < bounds_.size() && i < bounds_[s].size() ? bounds_[s][i] : 0;
  return t;
}

Status RateModel::measureBounds() {
  const Hierarchy& h = base_->hierarchy;
  const PatchLayout& layout = *coding_->layout;
  const uint32_t streams = uint32_t(coding_->streams.size()), base = h.vertexCount(0);
  std::vector<uint64_t> grant(streams);
  for (uint32_t s = 0; s < streams; ++s) grant[s] = coding_->streams[s].stream.bytes.size();
  auto full = decodeGrants(*base_, *coding_, grant);
  if (!full.ok()) return full.status();
  bounds_.assign(streams, {});
  // Cut i: every stream at its i-th doubling point (0 bytes, then 16, 32, ...), until
  // every stream is whole; each vertex above the base counts for the stream that owns it.
  for (int i = 0;; ++i) {
    bool cutAny = false;
    for (uint32_t s = 0; s < streams; ++s) {
      const uint64_t whole = coding_->streams[s].stream.bytes.size();
      grant[s] = std::min<uint64_t>(whole, i == 0 ? 0 : uint64_t(8) << i);
      cutAny |= grant[s] < whole;
    }
    if (!cutAny) break;
    auto cut = decodeGrants(*base_, *coding_, grant);
    if (!cut.ok()) return cut.status();
    std::vector<float> largest(streams, 0);
    for (uint32_t v = base; v < h.vertexCount(h.levels()); ++v) {
      const uint32_t s = layout.owner(v - base);
      largest[s] = std::max(largest[s], float((cut->positions[v] - full->positions[v]).norm()));
    }
    for (uint32_t s = 0; s < streams; ++s)
      if (grant[s] < coding_->streams[s].stream.bytes.size()) bounds_[s].push_back(largest[s]);
  }
  // Non-increasing along a table: each point's bound is the largest measured from it on.
  for (std::vector<float>& b : bounds_)
    for (size_t i = b.size(); i-- > 1;) b[i - 1] = std::max(b[i - 1], b[i]);
  return Status::Ok();
}

std::vector<uint64_t> RateModel::grants(uint64_t budget) const {
  // The whole streams' tables: a cut stream's table is a prefix of its whole one (but
  // for the cut), so encoder and readers follow one order.
  const uint32_t streams = uint32_t(coding_->streams.size());
  std::vector<std::vector<std::pair<double, double>>> tables(streams);
  for (uint32_t s = 0; s < streams; ++s)
    for (const TruncationRecord& t : table(s, coding_->streams[s].stream.bytes.size(), budget))
      tables[s].push_back({double(t.bytes), double(t.rmsError) * double(t.rmsError)});
  return fetchGrants(fetchOrderOf(tables), streams, budget);
}

Status RateModel::calibrate(unsigned threads, const FractionSink& progress) {
  const Hierarchy& h = base_->hierarchy;
  const std::vector<Triangle>& finest = h.faces(h.levels());
  const size_t stride = (finest.size() + kCalibrationFaces - 1) / kCalibrationFaces;
  std::optional<FaceSubset> subset;
  if (stride > 1) subset.emplace(finest, h.levels(), stride);
  TriMesh coded;
  if (subset) {
    coded = subset->of(base_->positions);
  } else {
    coded.positions = base_->positions;
    coded.triangles = finest;
  }
  MetricOptions quick;
  quick.samples = 2 * coded.triangles.size();
  quick.threads = threads;
  const uint64_t fullBytes = coding_->fullBytes();
  std::vector<double> bytes, ratio;
  for (int i = 1; i <= kCalibrationPoints; ++i) {
    quick.progress = partOf(progress, double(i - 1) / kCalibrationPoints, double(i) / kCalibrationPoints);
    const uint64_t budget =
        uint64_t(std::exp(std::log(64.0) + (std::log(double(std::max<uint64_t>(fullBytes, 65))) - std::log(64.0)) * i /
                                               double(kCalibrationPoints)));
    const std::vector<uint64_t> grant = grants(budget);  // the estimates' order
    const double error = totalError(grant);
    if (error <= 0) continue;
    auto decoded = decodeGrants(*base_, *coding_, grant);
    if (!decoded.ok()) return decoded.status();
    auto d = subset ? surfaceDistance(coded, subset->of(decoded->positions), quick)
                    : surfaceDistance(coded, *decoded, quick);
    if (!d.ok()) return d.status();
    bytes.push_back(double(budget));
    ratio.push_back(std::max(d->rms * d->rms, 1e-300) / error);
  }
  bytes_ = std::move(bytes);
  ratio_ = std::move(ratio);
  return measureBounds();
}

}  // namespace patchwave::encode
