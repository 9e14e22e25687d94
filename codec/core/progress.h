// Reporting to a ProgressSink (patchwave/progress.h) from the library's pipelines: the
// stages of one call in order, and plain fraction callbacks for their long loops.
#pragma once

#include <functional>
#include <utility>

#include "patchwave/progress.h"

namespace patchwave {

// Fractions of one piece of work done, in [0, 1]; may be empty (nobody listens).
using FractionSink = std::function<void(double)>;

// The part [begin, end) of `whole`: fractions of a piece of work that takes that share of
// it. Empty when `whole` is.
inline FractionSink partOf(const FractionSink& whole, double begin, double end) {
  if (!whole) return {};
  return [whole, begin, end](double f) { whole(begin + (end - begin) * f); };
}

// The stages of one call: start() ends the stage before (at 1) and opens the next (at
// 0); fractions() hands the open stage's loops a sink that passes on steps of at least
// a thousandth. Does nothing without a sink.
class StageProgress {
 public:
  explicit StageProgress(ProgressSink sink) : sink_(std::move(sink)) {}
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;

  void start(Stage stage) {
    finish();
    if (!sink_) return;
    stage_ = stage;
    open_ = true;
    last_ = 0;
    sink_(stage, 0.0);
  }
  // Ends the open stage, if any.
  void finish() {
    if (!open_) return;
    open_ = false;
    sink_(stage_, 1.0);
  }
  // For the open stage's loops; valid while this object lives.
  FractionSink fractions() {
    if (!sink_) return {};
    return [this](double f) {
      if (!open_ || !(f >= last_ + 1e-3) || f >= 1.0) return;
      last_ = f;
      sink_(stage_, f);
    };
  }

 private:
  ProgressSink sink_;
  Stage stage_ = Stage::kClean;
  bool open_ = false;
  double last_ = 0;
};

}  // namespace patchwave
