// The number of steps of a standalone run, refused when no count could hold it, and the steps
// of its outputs.
#pragma once
#include "hf/errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace hf {

// Steps of dt to reach end_time (the last one may end past it). A step not positive and finite,
// or more than 1e12 steps, is a usage error naming `where` (file and section): cast to an integer
// such a count would overflow or be zero, and the run would do nothing.
inline std::int64_t step_count(const std::string& where, double end_time, double dt) {
  constexpr double most = 1e12;
  if (!(std::isfinite(dt) && dt > 0)) {
    // An infinite critical step (no stiffness anywhere) would run no step at all.
    std::ostringstream m;
    m << where << " the time step comes out as " << dt << ", not a step a run can take";
    throw UsageError(m.str());
  }
  const double steps = std::ceil(end_time / dt - 1e-9);
  if (!(steps <= most)) {
    std::ostringstream m;
    m << where << " end_time = " << end_time << " takes " << steps << " steps of " << dt
      << ", more than the " << most << " a run may have";
    throw UsageError(m.str());
  }
  return std::int64_t(steps);
}

// When a standalone run of `steps` steps of dt writes its outputs, one every `interval` of model
// time: output m at the step nearest m intervals, so that their times stay on the interval (a
// fixed count of steps between outputs drifts from it by its rounding, output after output), at
// least a step after the one before, and at the last step, which always writes one. An interval
// longer than the run, however long, gives that last step alone.
class OutputSchedule {
public:
  OutputSchedule(double interval, double dt, std::int64_t steps)
      : steps_per_output_(interval / dt), steps_(steps), next_(step_of(1)) {}
  // The step of the next output.
  std::int64_t next() const { return next_; }
  // Whether an output falls on step `done`, reached with no step past next(); if so the one
  // after it is scheduled.
  bool due(std::int64_t done) {
    if (done < next_) return false;
    next_ = std::max(done + 1, step_of(++outputs_ + 1));
    return true;
  }

private:
  std::int64_t step_of(std::int64_t m) const {
    const double step = std::round(double(m) * steps_per_output_);
    return step < double(steps_) ? std::max<std::int64_t>(1, std::int64_t(step)) : steps_;
  }
  double steps_per_output_;
  std::int64_t steps_, outputs_ = 0, next_;
};

} // namespace hf
