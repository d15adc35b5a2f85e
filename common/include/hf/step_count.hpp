// The number of steps of a standalone run, refused when no count could hold it, and the steps
// between its outputs.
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

// Steps between the outputs of a standalone run of `steps` steps of dt, one every `interval` of
// model time: at least one, and at most the run (the last step always writes one), so that an
// interval longer than the run, however long, cannot overflow the count.
inline std::int64_t output_every(double interval, double dt, std::int64_t steps) {
  const double every = std::round(interval / dt);
  if (!(every < double(steps))) return std::max<std::int64_t>(1, steps);
  return std::max<std::int64_t>(1, std::int64_t(every));
}

} // namespace hf
