// Health of the fluid after each step: a NaN or non-positive density or a Mach number past the
// limit stops the run at once with what, where and when.
#include "hf/lbm/lattice.hpp"

#include "hf/errors.hpp"

#include "collision.hpp"

#include <cmath>
#include <sstream>

namespace hf::lbm {

template <typename T> bool Lattice<T>::last_step_sound() const {
  return bad_nodes_ == 0 && max_u2_ <= params_.max_mach * params_.max_mach * d2q9::cs2;
}

template <typename T> void Lattice<T>::check_health() {
  health_.step = step_;
  health_.max_mach = std::sqrt(max_u2_ / d2q9::cs2);
  if (last_step_sound()) return;
  const double limit_u2 = params_.max_mach * params_.max_mach * d2q9::cs2;
  // Locate the first offending node; the bulk pass only counted them.
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t node = index(i, j);
      if (kind_[node] != static_cast<std::uint8_t>(NodeKind::Fluid)) continue;
      double rho, ux, uy;
      node_moments(node, rho, ux, uy);
      const T density = T(rho); // as the bulk pass tested it
      if (bad_node(density))
        report_instability(std::isnan(density)   ? "density is NaN"
                           : std::isinf(density) ? "density overflowed"
                           : density > T(0)      ? "density underflowed"
                                                 : "density is not positive",
                           node);
      if (!(ux * ux + uy * uy <= limit_u2)) report_instability("Mach number past the limit", node);
    }
  report_instability("unstable", index(0, 0));
}

template <typename T>
void Lattice<T>::report_instability(const char* what, std::size_t node) const {
  const int i = column(node), j = row(node);
  double rho, ux, uy;
  node_moments(node, rho, ux, uy);
  std::ostringstream msg;
  msg << "lbm: unstable at step " << step_ << ": " << what << " at node (" << i << ", " << j
      << "): rho = " << rho << ", |u| = " << std::hypot(ux, uy)
      << ", Mach = " << d2q9::mach_number(std::hypot(ux, uy)) << " (limit " << params_.max_mach
      << "); lower the velocity or raise tau"
      << (injection_.mode != InjectionMode::None ? ", or lower the injection rate" : "");
  throw RunError(msg.str());
}

template bool Lattice<float>::last_step_sound() const;
template bool Lattice<double>::last_step_sound() const;
template void Lattice<float>::check_health();
template void Lattice<double>::check_health();

} // namespace hf::lbm
