// Progress of long work (remesh.h, encode.h): each stage as it starts and how much of it
// is done, for the caller to show. The library prints nothing; without a sink it does
// not even measure.
#pragma once

#include <cstdint>
#include <functional>

namespace patchwave {

enum class Stage : uint8_t {
  // remesh()
  kClean,
  kBaseMesh,  // decimation
  kLevels,    // quadrisections onto the input
  kMeasure,   // the remesh's quality figures
  // encodeBundle() (codec/encode/stages.h)
  kBaseCoding,
  kPartition,
  kStreamCoding,
  kCalibration,
  kRateControl,
  kAssembly,
};

// How a display names the stage: "clean", "base mesh", "levels", "measure", "base coding",
// "partition", "stream coding", "calibration", "rate control", "assembly".
inline const char* stageName(Stage stage) {
  switch (stage) {
    case Stage::kClean:
      return "clean";
    case Stage::kBaseMesh:
      return "base mesh";
    case Stage::kLevels:
      return "levels";
    case Stage::kMeasure:
      return "measure";
    case Stage::kBaseCoding:
      return "base coding";
    case Stage::kPartition:
      return "partition";
    case Stage::kStreamCoding:
      return "stream coding";
    case Stage::kCalibration:
      return "calibration";
    case Stage::kRateControl:
      return "rate control";
    case Stage::kAssembly:
      return "assembly";
  }
  return "?";
}

// Called on the caller's thread, stages in order: (stage, 0) as it starts, then
// fractions of it done as its long loops advance (rising, steps of at least a
// thousandth), and (stage, 1) as it ends. A call that fails ends without the last. A
// stage may come again: remesh() runs levels and measure once for each size it tries.
using ProgressSink = std::function<void(Stage stage, double fraction)>;

}  // namespace patchwave
