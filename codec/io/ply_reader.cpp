// PLY reader: ASCII and binary (either byte order). Vertex x, y, z may have any scalar
// type; faces come from the list `vertex_indices` (or `vertex_index`) of element `face`.
// Other properties and elements are skipped. One body walker serves all three
// encodings through a small "source" that either decodes bytes or parses tokens.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/byte_io.h"
#include "io/formats.h"
#include "io/mesh_builder.h"
#include "io/text_reader.h"

namespace patchwave::io {
namespace {

enum class PlyType : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct PlyTypeInfo {
  const char* name;     // the classic name
  const char* altName;  // the sized name
  size_t size;
  int64_t min, max;  // range of the integer types
};

constexpr PlyTypeInfo kTypes[] = {
    {"char", "int8", 1, INT8_MIN, INT8_MAX},
    {"uchar", "uint8", 1, 0, UINT8_MAX},
    {"short", "int16", 2, INT16_MIN, INT16_MAX},
    {"ushort", "uint16", 2, 0, UINT16_MAX},
    {"int", "int32", 4, INT32_MIN, INT32_MAX},
    {"uint", "uint32", 4, 0, UINT32_MAX},
    {"float", "float32", 4, 0, 0},
    {"double", "float64", 8, 0, 0},
};

const PlyTypeInfo& info(PlyType t) { return kTypes[static_cast<int>(t)]; }
size_t sizeOf(PlyType t) { return info(t).size; }
bool isInteger(PlyType t) { return t < PlyType::kFloat32; }

bool parseType(std::string_view s, PlyType& t) {
  for (int i = 0; i < 8; ++i)
    if (s == kTypes[i].name || s == kTypes[i].altName) {
      t = static_cast<PlyType>(i);
      return true;
    }
  return false;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the value's type, or a list's item type
  bool list = false;
  PlyType countType = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  size_t line = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyEncoding { kAscii, kBinaryLittle, kBinaryBig };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  size_t vertexElement = SIZE_MAX, faceElement = SIZE_MAX;
  std::vector<int> vertexRoles;     // per vertex property: 0, 1, 2 for x, y, z; -1 other
  size_t indexProperty = SIZE_MAX;  // the face property holding the index list
};

Status parseHeader(TextReader& t, PlyHeader& h) {
  std::string_view tok;
  if (!t.tokenOnLine(tok) || tok != "ply") return t.errorAt(1, "not a PLY file (the first line is not 'ply')");
  bool haveFormat = false;
  for (;;) {
    if (!t.nextLine()) return t.errorHere("the header has no 'end_header' line");
    if (!t.tokenOnLine(tok)) continue;
    if (tok == "end_header") {
      t.nextLine();  // the body starts right after this line's newline
      break;
    }
    if (tok == "comment" || tok == "obj_info") continue;
    if (tok == "format") {
      std::string_view enc, version;
      if (!t.tokenOnLine(enc) || !t.tokenOnLine(version)) return t.error("incomplete 'format' line");
      if (enc == "ascii")
        h.encoding = PlyEncoding::kAscii;
      else if (enc == "binary_little_endian")
        h.encoding = PlyEncoding::kBinaryLittle;
      else if (enc == "binary_big_endian")
        h.encoding = PlyEncoding::kBinaryBig;
      else
        return t.error("unknown PLY format " + quoted(enc));
      haveFormat = true;
    } else if (tok == "element") {
      std::string_view name, count;
      if (!t.tokenOnLine(name) || !t.tokenOnLine(count)) return t.error("incomplete 'element' line");
      PlyElement el;
      el.name = std::string(name);
      el.line = t.tokenLine();
      if (!parseInteger(count, el.count)) return t.error("bad element count " + quoted(count));
      h.elements.push_back(std::move(el));
    } else if (tok == "property") {
      if (h.elements.empty()) return t.error("'property' before any 'element'");
      PlyProperty p;
      std::string_view type, name;
      if (!t.tokenOnLine(type)) return t.error("incomplete 'property' line");
      if (type == "list") {
        p.list = true;
        std::string_view countType;
        if (!t.tokenOnLine(countType) || !t.tokenOnLine(type)) return t.error("incomplete 'property list' line");
        if (!parseType(countType, p.countType)) return t.error("unknown property type " + quoted(countType));
        if (!isInteger(p.countType)) return t.error("a list count must have an integer type, not " + quoted(countType));
      }
      if (!parseType(type, p.type)) return t.error("unknown property type " + quoted(type));
      if (!t.tokenOnLine(name)) return t.error("a 'property' line without a name");
      p.name = std::string(name);
      h.elements.back().properties.push_back(std::move(p));
    } else {
      return t.error("unknown header keyword " + quoted(tok));
    }
  }
  if (!haveFormat) return t.errorAt(1, "the header has no 'format' line");
  return Status::Ok();
}

// Finds the vertex coordinates and the face index list.
Status findLayout(const TextReader& t, const std::string& name, PlyHeader& h) {
  for (size_t e = 0; e < h.elements.size(); ++e) {
    if (h.elements[e].name == "vertex" && h.vertexElement == SIZE_MAX) h.vertexElement = e;
    if (h.elements[e].name == "face" && h.faceElement == SIZE_MAX) h.faceElement = e;
  }
  if (h.faceElement == SIZE_MAX)
    return pointCloudError(name, h.vertexElement == SIZE_MAX ? 0 : h.elements[h.vertexElement].count,
                           " (no 'face' element)");
  if (h.vertexElement == SIZE_MAX) return fileError(name, "the header has no 'vertex' element");

  const PlyElement& v = h.elements[h.vertexElement];
  h.vertexRoles.assign(v.properties.size(), -1);
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    bool found = false;
    for (size_t p = 0; p < v.properties.size() && !found; ++p)
      if (v.properties[p].name == axes[a]) {
        if (v.properties[p].list) return t.errorAt(v.line, std::string("vertex property '") + axes[a] + "' is a list");
        h.vertexRoles[p] = a;
        found = true;
      }
    if (!found) return t.errorAt(v.line, std::string("element 'vertex' has no property '") + axes[a] + "'");
  }

  const PlyElement& f = h.elements[h.faceElement];
  for (size_t p = 0; p < f.properties.size(); ++p)
    if (f.properties[p].name == "vertex_indices" || f.properties[p].name == "vertex_index") {
      if (!f.properties[p].list) return t.errorAt(f.line, "face property '" + f.properties[p].name + "' is not a list");
      if (!isInteger(f.properties[p].type)) return t.errorAt(f.line, "face indices must have an integer type");
      h.indexProperty = p;
      break;
    }
  if (h.indexProperty == SIZE_MAX) return t.errorAt(f.line, "element 'face' has no list 'vertex_indices'");
  if (v.count > UINT32_MAX) return Unsupported(name + ": more than 2^32-1 vertices are not supported");
  return Status::Ok();
}

// The fewest bytes an entry of `el` can take: its scalars and list counts in binary,
// two bytes a token in ASCII. With `withIndices`, a face also holds three indices.
uint64_t minEntrySize(const PlyHeader& h, const PlyElement& el, bool withIndices) {
  const bool ascii = h.encoding == PlyEncoding::kAscii;
  uint64_t size = 0;
  for (size_t p = 0; p < el.properties.size(); ++p) {
    const PlyProperty& prop = el.properties[p];
    size += ascii ? 2 : sizeOf(prop.list ? prop.countType : prop.type);
    if (withIndices && p == h.indexProperty) size += 3 * (ascii ? 2 : sizeOf(prop.type));
  }
  return size;
}

// Refuses counts the body cannot hold before anything is allocated. Lists count as
// empty here, so that a short face gets its own, clearer message when it is read.
Status checkCounts(const TextReader& t, const PlyHeader& h, uint64_t bodyBytes) {
  const bool ascii = h.encoding == PlyEncoding::kAscii;
  const uint64_t available = ascii ? bodyBytes + 1 : bodyBytes;  // the last token needs no separator
  uint64_t used = 0;
  for (size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    const uint64_t minSize = minEntrySize(h, el, false);
    if (minSize == 0) continue;  // an element without properties occupies no bytes
    const uint64_t room = (available - used) / minSize;
    if (el.count > room)
      return t.errorAt(el.line, "element '" + el.name + "' declares " + std::to_string(el.count) +
                                    " entries, but the " + std::to_string(bodyBytes) +
                                    " bytes after the header can hold at most " + std::to_string(room));
    used += el.count * minSize;
  }
  return Status::Ok();
}

// Says which entry a failing read was in: "face list (face 17 of 69451)".
struct Where {
  const char* kind;       // "vertex data", "face list", "element data"
  std::string_view item;  // "vertex", "face", or the element's name
  uint64_t index, count;
};

std::string describe(const Where& w) { return std::string(w.item) + " " + ordinal(w.index, w.count); }

// Binary body: values decoded from bytes in either byte order.
class BinarySource {
 public:
  BinarySource(ByteReader& r, Endian e, std::string_view name) : r_(r), endian_(e), name_(name) {}

  bool scalar(PlyType t, double& v) {
    mark_ = r_.offset();
    const uint8_t* p = r_.take(sizeOf(t));
    if (!p) return false;
    switch (t) {
      case PlyType::kFloat32:
        v = loadScalar<float>(p, endian_);
        break;
      case PlyType::kFloat64:
        v = loadScalar<double>(p, endian_);
        break;
      default:
        v = double(loadInteger(p, t));
        break;
    }
    return true;
  }
  bool integer(PlyType t, int64_t& v) {  // t is an integer type (the header checks)
    mark_ = r_.offset();
    const uint8_t* p = r_.take(sizeOf(t));
    if (!p) return false;
    v = loadInteger(p, t);
    return true;
  }
  bool skip(PlyType t, uint64_t n) {
    mark_ = r_.offset();
    if (n > r_.remaining() / sizeOf(t)) return false;
    return r_.skip(n * sizeOf(t));
  }
  size_t mark() const { return mark_; }
  Status failed(const Where& w) const {
    return errorAt(r_.offset(), std::string("truncated ") + w.kind + " (" + describe(w) + ")");
  }
  Status errorAt(size_t at, std::string_view message) const { return locatedError(name_, "byte", at, message); }

 private:
  int64_t loadInteger(const uint8_t* p, PlyType t) const {
    switch (t) {
      case PlyType::kInt8:
        return loadScalar<int8_t>(p, endian_);
      case PlyType::kUint8:
        return loadScalar<uint8_t>(p, endian_);
      case PlyType::kInt16:
        return loadScalar<int16_t>(p, endian_);
      case PlyType::kUint16:
        return loadScalar<uint16_t>(p, endian_);
      case PlyType::kInt32:
        return loadScalar<int32_t>(p, endian_);
      case PlyType::kUint32:
        return loadScalar<uint32_t>(p, endian_);
      default:
        return 0;
    }
  }

  ByteReader& r_;
  Endian endian_;
  std::string_view name_;
  size_t mark_ = 0;
};

// ASCII body: whitespace-separated tokens, whatever the line breaks.
class AsciiSource {
 public:
  explicit AsciiSource(TextReader& t) : t_(t) {}

  bool scalar(PlyType t, double& v) {
    if (!next()) return false;
    if (isInteger(t)) {
      int64_t i;
      if (!parseInteger(tok_, i) || !fits(t, i)) return bad(t);
      v = double(i);
      return true;
    }
    double parsed;
    if (!parseDouble(tok_, parsed)) return bad(t);
    // A float property holds a float, as it would in a binary file. (Rounded from a
    // separate variable: GCC 12.2 -O2 can drop an in-place x = double(float(x)).)
    v = t == PlyType::kFloat32 ? double(float(parsed)) : parsed;
    return true;
  }
  bool integer(PlyType t, int64_t& v) {
    if (!next()) return false;
    return (parseInteger(tok_, v) && fits(t, v)) || bad(t);
  }
  bool skip(PlyType t, uint64_t n) {
    for (uint64_t i = 0; i < n; ++i) {
      double v;
      if (!scalar(t, v)) return false;
    }
    return true;
  }
  size_t mark() const { return t_.tokenLine(); }
  Status failed(const Where& w) const {
    if (atEnd_) return t_.errorHere("the file ends inside " + describe(w));
    return t_.error(std::string("expected ") + info(badType_).name + " in " + describe(w) + ", found " + quoted(tok_));
  }
  Status errorAt(size_t line, std::string_view message) const { return t_.errorAt(line, message); }

 private:
  static bool fits(PlyType t, int64_t v) { return v >= info(t).min && v <= info(t).max; }
  bool next() {
    atEnd_ = !t_.token(tok_);
    return !atEnd_;
  }
  bool bad(PlyType t) {
    badType_ = t;
    return false;
  }

  TextReader& t_;
  std::string_view tok_;
  bool atEnd_ = false;
  PlyType badType_ = PlyType::kFloat32;
};

template <class Source>
Status skipProperty(Source& src, const PlyProperty& p, const Where& w) {
  if (!p.list) return src.skip(p.type, 1) ? Status::Ok() : src.failed(w);
  int64_t n;
  if (!src.integer(p.countType, n)) return src.failed(w);
  if (n < 0) return src.errorAt(src.mark(), "negative list length in " + describe(w));
  return src.skip(p.type, uint64_t(n)) ? Status::Ok() : src.failed(w);
}

template <class Source>
Status readVertices(Source& src, const PlyHeader& h, TriMesh& mesh) {
  const PlyElement& el = h.elements[h.vertexElement];
  for (uint64_t i = 0; i < el.count; ++i) {
    const Where w{"vertex data", "vertex", i, el.count};
    double xyz[3] = {0, 0, 0};
    size_t at[3] = {0, 0, 0};
    for (size_t p = 0; p < el.properties.size(); ++p) {
      const int role = h.vertexRoles[p];
      if (role < 0) {
        PW_RETURN_IF_ERROR(skipProperty(src, el.properties[p], w));
      } else {
        if (!src.scalar(el.properties[p].type, xyz[role])) return src.failed(w);
        at[role] = src.mark();
      }
    }
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(xyz[a]))
        return src.errorAt(at[a], "vertex " + ordinal(i, el.count) + " has a non-finite coordinate (" +
                                      (std::isnan(xyz[a]) ? "nan" : "inf") + ")");
    mesh.positions[i] = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  return Status::Ok();
}

template <class Source>
Status readFaces(Source& src, const PlyHeader& h, TriMesh& mesh) {
  const PlyElement& el = h.elements[h.faceElement];
  const uint64_t vertexCount = h.elements[h.vertexElement].count;
  // Grows with the indices actually read, never by a count taken from the file.
  std::vector<uint32_t> poly;
  for (uint64_t i = 0; i < el.count; ++i) {
    const Where w{"face list", "face", i, el.count};
    for (size_t p = 0; p < el.properties.size(); ++p) {
      const PlyProperty& prop = el.properties[p];
      if (p != h.indexProperty) {
        PW_RETURN_IF_ERROR(skipProperty(src, prop, w));
        continue;
      }
      int64_t n;
      if (!src.integer(prop.countType, n)) return src.failed(w);
      if (n < 3)
        return src.errorAt(
            src.mark(), "face " + ordinal(i, el.count) + " has " + std::to_string(n) + " vertices (at least 3 needed)");
      poly.clear();
      for (int64_t k = 0; k < n; ++k) {
        int64_t v;
        if (!src.integer(prop.type, v)) return src.failed(w);
        if (v < 0 || uint64_t(v) >= vertexCount)
          return src.errorAt(src.mark(), "face " + ordinal(i, el.count) + ": vertex index " + std::to_string(v) +
                                             " out of range (" + std::to_string(vertexCount) + " vertices)");
        poly.push_back(uint32_t(v));
      }
      addPolygon(mesh.triangles, poly.data(), poly.size());
    }
  }
  return Status::Ok();
}

template <class Source>
Status readBody(Source& src, const PlyHeader& h, TriMesh& mesh) {
  for (size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    if (el.properties.empty()) continue;
    if (e == h.vertexElement) {
      PW_RETURN_IF_ERROR(readVertices(src, h, mesh));
    } else if (e == h.faceElement) {
      PW_RETURN_IF_ERROR(readFaces(src, h, mesh));
    } else {
      for (uint64_t i = 0; i < el.count; ++i) {
        const Where w{"element data", el.name, i, el.count};
        for (const PlyProperty& p : el.properties) PW_RETURN_IF_ERROR(skipProperty(src, p, w));
      }
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<TriMesh> readPly(std::string_view bytes, const std::string& name) {
  TextReader text(bytes, name, /*comments=*/false);
  PlyHeader h;
  PW_RETURN_IF_ERROR(parseHeader(text, h));
  PW_RETURN_IF_ERROR(findLayout(text, name, h));
  PW_RETURN_IF_ERROR(checkCounts(text, h, text.remaining()));

  TriMesh mesh;
  mesh.positions.resize(size_t(h.elements[h.vertexElement].count));
  // Reserve no more faces than the body could hold at three indices each.
  const PlyElement& faces = h.elements[h.faceElement];
  mesh.triangles.reserve(
      size_t(std::min<uint64_t>(faces.count, (text.remaining() + 1) / minEntrySize(h, faces, true))));
  if (h.encoding == PlyEncoding::kAscii) {
    AsciiSource src(text);
    PW_RETURN_IF_ERROR(readBody(src, h, mesh));
  } else {
    ByteReader bytesReader(bytes, text.offset());
    BinarySource src(bytesReader, h.encoding == PlyEncoding::kBinaryLittle ? Endian::kLittle : Endian::kBig, name);
    PW_RETURN_IF_ERROR(readBody(src, h, mesh));
  }
  PW_RETURN_IF_ERROR(checkHasFaces(name, mesh, h.elements[h.faceElement].count));
  return mesh;
}

}  // namespace patchwave::io
