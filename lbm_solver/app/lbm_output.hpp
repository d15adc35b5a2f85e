// LBM output in the run folder: lbm.h5 (a group per output with gauge pressure, velocity, node
// kind and density in lattice units, all in C order (ny, nx)), lbm.xmf for ParaView.
#pragma once
#include "lbm_case.hpp"
#include <string>
#include <vector>

namespace hf::lbm {

class LbmOutput {
public:
  LbmOutput(const std::string& run_dir, const std::string& case_text, const LbmCase& lc);
  // Writes output number `index`; returns its XDMF grid (paths relative to the run folder).
  // `forces` (fx, fy, torque per disc, model units) is stored beside the fields when not empty.
  template <typename T>
  std::string write(const Lattice<T>& lat, std::int64_t index, double t,
                    const std::vector<double>& forces);

private:
  std::string dir_, h5_;
  const LbmCase& case_;
  std::vector<std::string> steps_;
  std::vector<double> rho_, ux_, uy_, p_, u3_;
  std::vector<std::uint8_t> kind_;
};

} // namespace hf::lbm
