#include "hf/cp/kinematics_filter.hpp"

#include <algorithm>

namespace hf::cp {

bool merge_into(const Kinematics& part, Kinematics& full) {
  for (const std::uint32_t i : part.index)
    if (i >= full.size()) return false;
  for (std::size_t k = 0; k < part.size(); ++k) {
    const std::size_t i = part.index[k];
    full.x[2 * i] = part.x[2 * k];
    full.x[2 * i + 1] = part.x[2 * k + 1];
    full.v[2 * i] = part.v[2 * k];
    full.v[2 * i + 1] = part.v[2 * k + 1];
    full.omega[i] = part.omega[k];
  }
  return true;
}

void KinematicsFilter::reset(const Kinematics& initial, double limit) {
  limit2_ = limit * limit;
  sent_x_ = initial.x;
  // Until the LBM has answered once, every particle counts as wetted.
  felt_.assign(initial.size(), 1);
}

void KinematicsFilter::felt(const Forces& forces) {
  std::fill(felt_.begin(), felt_.end(), 0);
  for (const std::uint32_t i : forces.index)
    if (i < felt_.size()) felt_[i] = 1;
}

const Kinematics& KinematicsFilter::select(const Kinematics& all) {
  if (limit2_ == 0) return all;
  out_.index.clear();
  out_.x.clear();
  out_.v.clear();
  out_.omega.clear();
  for (std::size_t k = 0; k < all.size(); ++k) {
    const std::uint32_t i = all.index[k];
    const double dx = all.x[2 * k] - sent_x_[2 * i], dy = all.x[2 * k + 1] - sent_x_[2 * i + 1];
    if (!felt_[i] && dx * dx + dy * dy <= limit2_) continue;
    out_.index.push_back(i);
    out_.x.insert(out_.x.end(), {all.x[2 * k], all.x[2 * k + 1]});
    out_.v.insert(out_.v.end(), {all.v[2 * k], all.v[2 * k + 1]});
    out_.omega.push_back(all.omega[k]);
    sent_x_[2 * i] = all.x[2 * k];
    sent_x_[2 * i + 1] = all.x[2 * k + 1];
  }
  return out_;
}

} // namespace hf::cp
