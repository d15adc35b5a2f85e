// The weights of Yu et al. 2003 interpolated bounce-back on one link, from its wall fraction, and
// the value it sends back into the fluid, and what a disc's links sum to; shared by the dense link
// passes and compact steps.
#pragma once

namespace hf::lbm {

// The seed's Eq. 5: f_out = [(1 - d) f_a(x_b) + d f_a(x_f) + d f_abar(x_ff) - wall] / (1 + d), all
// after streaming (x_b: what x_f sent towards the wall; x_f: what arrived there from x_ff; x_ff:
// what x_f sent away from the wall); plain bounce-back is the weights 0, 1, 0, 1.
template <typename T> struct LinkWeights { T arrived, in, away, wall; };

template <typename T> inline LinkWeights<T> link_weights(bool interpolated, double delta) {
  if (!interpolated) return {T(0), T(1), T(0), T(1)};
  const double inv = 1.0 / (1.0 + delta);
  return {T((1.0 - delta) * inv), T(delta * inv), T(delta * inv), T(inv)};
}

// A disc's momentum exchange summed over its links in one step, and its wall-term drag terms
// (see Lattice::drag()).
struct LinkSums {
  double fx = 0.0, fy = 0.0, torque = 0.0, dxx = 0.0, dxy = 0.0, dyy = 0.0, dr = 0.0;
};

template <typename T>
inline T link_out(const LinkWeights<T>& lw, T f_arrived, T f_in, T f_away, T wall_term) {
  return lw.arrived * f_arrived + lw.in * f_in + lw.away * f_away - lw.wall * wall_term;
}

} // namespace hf::lbm
