// `patchwave decode IN.pwb -o OUT`: a bundle, or a prefix of it, to a mesh: whole (the
// exact mesh when the bundle ends with its tail), cut to a byte budget, or selectively
// (a region of interest of patches).
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command_util.h"
#include "commands.h"
#include "patchwave/decode.h"
#include "patchwave/io.h"

namespace patchwave::tools {

namespace {

struct DecodeCommand {
  std::string input, output;
  uint64_t bytes = 0, prefixBytes = 0;
  std::string roi, others = "base";
  int depth = -1;
  bool progressive = false;
};

bool isDigits(const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; }

// A decimal number of at most `limit`, or nothing (not digits, or past the limit).
std::optional<uint64_t> decimal(const std::string& s, uint64_t limit) {
  if (!isDigits(s)) return std::nullopt;
  uint64_t v = 0;
  for (const char c : s) {
    const uint64_t digit = uint64_t(c - '0');
    if (v > (limit - digit) / 10) return std::nullopt;
    v = v * 10 + digit;
  }
  return v;
}

// --roi P[,P...]: the patch numbers.
std::vector<uint32_t> roiPatches(const std::string& roi) {
  std::vector<uint32_t> patches;
  size_t at = 0;
  while (at < roi.size()) {
    const size_t comma = roi.find(',', at);
    const std::string item = roi.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    const std::optional<uint64_t> patch = decimal(item, UINT32_MAX);
    if (!patch) throw Failure{"--roi: '" + item + "' is not a patch number"};
    patches.push_back(uint32_t(*patch));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return patches;
}

// --roi and --others base|subdiv|BYTES into a selective decoding request.
SelectiveDecode selectiveRequest(const DecodeCommand& c) {
  SelectiveDecode r;
  if (c.bytes) r.bytes = c.bytes;
  r.depth = c.depth;
  r.exact = c.progressive ? ExactUse::kNever : ExactUse::kWhenWhole;
  r.roi = roiPatches(c.roi);
  if (c.others == "base") {
    r.others = OthersMode::kBase;
  } else if (c.others == "subdiv") {
    r.others = OthersMode::kSubdivision;
  } else if (const std::optional<uint64_t> bytes = decimal(c.others, UINT64_MAX)) {
    r.others = OthersMode::kBytes;
    r.othersBytes = *bytes;
  } else {
    throw Failure{"--others: '" + c.others + "' is not base, subdiv or a byte count"};
  }
  return r;
}

void runDecode(const DecodeCommand& c) {
  const bool whole = c.prefixBytes || (c.roi.empty() && !c.bytes);
  const SelectiveDecode request = whole ? SelectiveDecode{} : selectiveRequest(c);  // options first
  const std::vector<uint8_t> file = orFail(readFile(c.input));
  DecodeReport report;
  TriMesh m;
  if (whole) {
    m = orFail(decodeBundleFile(file, c.prefixBytes ? c.prefixBytes : UINT64_MAX, c.depth, &report,
                                c.progressive ? ExactUse::kNever : ExactUse::kWhenWhole),
               c.input);
  } else {
    m = orFail(decodeBundleSelective(file, request, &report), c.input).mesh;
  }
  for (const std::string& note : report.notes)
    std::fprintf(stderr, "patchwave: warning: %s: %s\n", c.input.c_str(), note.c_str());
  orFail(writeMesh(c.output, m));
  std::printf("%s: %zu vertices, %zu faces from %llu of %zu bytes%s\n", c.output.c_str(), m.positions.size(),
              m.triangles.size(), (unsigned long long)report.bytesUsed, file.size(),
              report.exact ? " (the exact mesh)" : "");
}

}  // namespace

Command addDecodeCommand(CLI::App& app) {
  auto c = std::make_shared<DecodeCommand>();
  CLI::App* decode = app.add_subcommand("decode", "Decode a bundle, or a prefix of it, to a mesh");
  decode->add_option("IN", c->input, "Bundle (.pwb)")->required();
  decode->add_option("-o,--output", c->output, "Mesh to write (PLY, OBJ, GLB)")->required();
  decode->add_option("--bytes", c->bytes,
                     "Spend N bytes (header, index, base and streams) in the encoder's "
                     "rate-distortion order");
  decode->add_option("--prefix", c->prefixBytes, "Decode only the first N bytes of the file (an interrupted download)");
  decode->add_option("--roi", c->roi, "Region of interest: patches P[,P...] (their streams and seams)");
  decode->add_option("--others", c->others,
                     "Patches outside the ROI: base, subdiv (no details) or BYTES of their streams");
  decode->add_option("--depth", c->depth, "Subdivision depth to synthesise (default: all levels)");
  decode->add_flag("--progressive", c->progressive,
                   "The surface of the streams (the remesh) even when the bundle's exact tail is there");
  return {decode, [c] { runDecode(*c); }};
}

}  // namespace patchwave::tools
