// writeMesh: checks the mesh and options once for every writer, encodes, optionally
// gzips ("*.gz"), and replaces the file atomically.

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>

#include "io/formats.h"
#include "io/mesh_builder.h"
#include "patchwave/io.h"

namespace patchwave {
namespace {

Status validate(const std::string& path, const TriMesh& mesh, const WriteOptions& options) {
  if (mesh.triangles.empty()) return InvalidArgument(path + ": the mesh has no faces");
  const uint64_t n = mesh.vertexCount();
  for (size_t f = 0; f < mesh.faceCount(); ++f)
    for (uint32_t v : mesh.triangles[f])
      if (v >= n)
        return InvalidArgument(path + ": face " + io::ordinal(f, mesh.faceCount()) + ": vertex index " +
                               std::to_string(v) + " out of range (" + std::to_string(n) + " vertices)");
  for (size_t i = 0; i < mesh.vertexCount(); ++i)
    if (!io::isFinite(mesh.positions[i]))
      return InvalidArgument(path + ": vertex " + io::ordinal(i, n) + " has a non-finite coordinate");
  if (!options.vertexColors.empty() && options.vertexColors.size() != n)
    return InvalidArgument(path + ": " + std::to_string(options.vertexColors.size()) + " vertex colours for " +
                           std::to_string(n) + " vertices");
  if (!options.faceColors.empty() && options.faceColors.size() != mesh.faceCount())
    return InvalidArgument(path + ": " + std::to_string(options.faceColors.size()) + " face colours for " +
                           std::to_string(mesh.faceCount()) + " faces");
  return Status::Ok();
}

bool endsWithGz(const std::string& path) {
  if (path.size() < 3) return false;
  std::string tail = path.substr(path.size() - 3);
  for (char& c : tail) c = char(std::tolower(static_cast<unsigned char>(c)));
  return tail == ".gz";
}

Status writeAll(int fd, std::string_view bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return IoError(std::strerror(errno));
    }
    done += size_t(n);
  }
  return Status::Ok();
}

}  // namespace

namespace io {

Status writeFileAtomically(const std::string& path, std::string_view bytes) {
  const std::filesystem::path target(path);
  const std::string file = target.filename().string();
  if (file.empty()) return InvalidArgument(path + ": not a file name");
  // Hidden, beside the target (so the rename stays on one file system), and unique to
  // this process and call.
  static std::atomic<unsigned> counter{0};
  std::string temp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temp =
        (target.parent_path() / ("." + file + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++)))
            .string();
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) return IoError(path + ": cannot write: " + std::strerror(errno));
  }
  if (fd < 0) return IoError(path + ": cannot create a temporary file beside it");

  Status status = writeAll(fd, bytes);
  // fsync before rename, so that a crash cannot leave the new name with missing data.
  if (status.ok() && ::fsync(fd) != 0) status = IoError(std::strerror(errno));
  if (::close(fd) != 0 && status.ok()) status = IoError(std::strerror(errno));
  if (status.ok() && std::rename(temp.c_str(), path.c_str()) != 0) status = IoError(std::strerror(errno));
  if (!status.ok()) {
    ::unlink(temp.c_str());
    return IoError(path + ": cannot write: " + status.message());
  }
  return Status::Ok();
}

}  // namespace io

Status writeMesh(const std::string& path, const TriMesh& mesh, const WriteOptions& options) {
  try {
    PW_RETURN_IF_ERROR(validate(path, mesh, options));
    const MeshFormat format = formatFromPath(path);
    if ((format == MeshFormat::kObj || format == MeshFormat::kGlb) && !options.faceColors.empty())
      return InvalidArgument(path + ": face colours can only be written to PLY");
    std::string bytes;
    switch (format) {
      case MeshFormat::kPly:
        bytes = io::encodePly(mesh, options);
        break;
      case MeshFormat::kObj:
        bytes = io::encodeObj(mesh, options);
        break;
      case MeshFormat::kGlb: {
        StatusOr<std::string> glb = io::encodeGlb(mesh, options);
        if (!glb.ok()) return Status(glb.status().code(), path + ": " + glb.status().message());
        bytes = std::move(*glb);
        break;
      }
      default:
        return InvalidArgument(path + ": cannot write " + formatName(format) +
                               " files (the name must end in .ply, .obj or .glb, optionally with .gz)");
    }
    if (endsWithGz(path)) bytes = io::gzip(bytes);
    return io::writeFileAtomically(path, bytes);
  } catch (const std::bad_alloc&) {
    return IoError(path + ": out of memory");
  }
}

}  // namespace patchwave
