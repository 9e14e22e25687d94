// gzip in memory, for reading "*.gz" (or any gzip stream, found by its magic bytes) and
// for writing a "*.gz" name.

#include <zlib.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <new>
#include <string>

#include "io/formats.h"
#include "io/mesh_builder.h"

namespace patchwave::io {
namespace {

// A bound on what a gzip file may inflate to, so that a small crafted file cannot make
// the reader claim all memory. It is far above any mesh whose indices fit in 32 bits.
constexpr uint64_t kMaxInflatedBytes = uint64_t(1) << 34;

// zlib counts in uInt: feed it at most this much per call.
constexpr size_t kMaxChunk = size_t(UINT_MAX);

}  // namespace

bool isGzip(std::string_view b) {
  return b.size() >= 2 && static_cast<unsigned char>(b[0]) == 0x1f && static_cast<unsigned char>(b[1]) == 0x8b;
}

StatusOr<std::string> gunzip(std::string_view bytes, const std::string& name) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 16) != Z_OK) return IoError(name + ": cannot start zlib");
  std::string out;
  // Start from a guess of the ratio and grow by doubling; the size in the gzip trailer
  // is modulo 2^32 and is not trusted.
  out.resize(std::min<uint64_t>(kMaxInflatedBytes, std::max<uint64_t>(uint64_t(bytes.size()) * 4, 1 << 16)));
  size_t inPos = 0, outPos = 0;
  Status status;
  for (;;) {
    if (outPos == out.size()) {
      if (out.size() >= kMaxInflatedBytes) {
        status = Unsupported(name + ": inflates to more than " + std::to_string(kMaxInflatedBytes >> 30) + " GiB");
        break;
      }
      out.resize(std::min<uint64_t>(kMaxInflatedBytes, uint64_t(out.size()) * 2));
    }
    const size_t inChunk = std::min(kMaxChunk, bytes.size() - inPos);
    const size_t outChunk = std::min(kMaxChunk, out.size() - outPos);
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + inPos));
    zs.avail_in = uInt(inChunk);
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + outPos);
    zs.avail_out = uInt(outChunk);
    const int ret = inflate(&zs, Z_NO_FLUSH);
    inPos += inChunk - zs.avail_in;
    outPos += outChunk - zs.avail_out;
    if (ret == Z_STREAM_END) {
      if (inPos == bytes.size()) break;
      // gzip allows several members one after another; anything else is damage.
      if (!isGzip(bytes.substr(inPos))) {
        status = locatedError(name, "byte", inPos, "unexpected data after the end of the gzip stream");
        break;
      }
      inflateReset(&zs);
      continue;
    }
    if (ret == Z_OK) continue;
    if (ret == Z_BUF_ERROR && inPos == bytes.size() && zs.avail_out > 0) {  // input used up early
      status = locatedError(name, "byte", inPos, "truncated gzip data");
      break;
    }
    if (ret == Z_BUF_ERROR) continue;  // a chunk boundary: the next round moves on
    if (ret == Z_MEM_ERROR) {
      status = IoError(name + ": out of memory while inflating");
      break;
    }
    status =
        locatedError(name, "byte", inPos, std::string("corrupt gzip data (") + (zs.msg ? zs.msg : "bad stream") + ")");
    break;
  }
  inflateEnd(&zs);
  if (!status.ok()) return status;
  out.resize(outPos);
  return out;
}

std::string gzip(std::string_view bytes) {
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw std::bad_alloc();
  std::string out;
  out.resize(deflateBound(&zs, uLong(bytes.size())) + 64);
  size_t inPos = 0, outPos = 0;
  for (;;) {
    if (outPos == out.size()) out.resize(out.size() * 2);
    const size_t inChunk = std::min(kMaxChunk, bytes.size() - inPos);
    const size_t outChunk = std::min(kMaxChunk, out.size() - outPos);
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + inPos));
    zs.avail_in = uInt(inChunk);
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + outPos);
    zs.avail_out = uInt(outChunk);
    const bool last = inPos + inChunk == bytes.size();
    const int ret = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
    inPos += inChunk - zs.avail_in;
    outPos += outChunk - zs.avail_out;
    if (ret == Z_STREAM_END) break;
    if (ret != Z_OK && ret != Z_BUF_ERROR) {
      deflateEnd(&zs);
      throw std::bad_alloc();  // deflate fails only when it cannot get memory
    }
  }
  deflateEnd(&zs);
  out.resize(outPos);
  return out;
}

}  // namespace patchwave::io
