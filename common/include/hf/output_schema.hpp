// The [output] section, shared by every executable so that a coupled case reads the same
// everywhere.
#pragma once
#include "hf/schema.hpp"

namespace hf {

inline Schema output_schema() {
  Schema s;
  s.name = "output";
  s.params = {
      Param::text("folder", "run folder for every output file; relative to the working directory")
          .def("\"\""),
      Param::real("interval", "model time", "time between outputs; 0 writes 10 evenly spaced")
          .def("0.0")
          .at_least(0),
  };
  return s;
}

} // namespace hf
