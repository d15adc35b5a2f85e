// DEM speed, one JSON object per line: case, particles, threads, steps, particle_steps_per_s
// (the median of several timed blocks, as the machine is shared), plus what the case did.
//   compression_10k: 10,000 frictional discs, radii 0.1-1, dense, under slow compression by a wall.
//   bonded_rock_7317: the reference scene bonded into a rock, bonds breaking under a borehole
//                     pressure applied as a radial force on the discs lining the hole.
//   neighbor_build_10k: one build of the Verlet list of the 10,000 discs, with the library's
//                     search (each pair found by its larger disc, reach 2 r_i + skin) against a
//                     single-size grid of cells 2 r_max + skin scanning 3 x 3 cells.
// Usage: dem_bench [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "hf/dem/neighbor_grid.hpp"
#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"

namespace {

using hf::dem::System;

struct Timing {
  double median_rate;
  std::int64_t steps;
};

// Runs `blocks` timed blocks of `steps` steps after a warm-up block; `each_block` loads the system.
template <class Load>
Timing time_blocks(System& sys, int blocks, std::int64_t steps, Load each_block) {
  each_block(sys);
  sys.step(steps / 4);
  std::vector<double> rates;
  for (int b = 0; b < blocks; ++b) {
    each_block(sys);
    const auto t0 = std::chrono::steady_clock::now();
    sys.step(steps);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rates.push_back(static_cast<double>(sys.particles().size()) * static_cast<double>(steps) / s);
  }
  std::sort(rates.begin(), rates.end());
  return {rates[rates.size() / 2], steps * blocks};
}

hf::dem::Wall wall(double px, double py, double nx, double ny) {
  hf::dem::Wall w;
  w.px = px;
  w.py = py;
  w.nx = nx;
  w.ny = ny;
  return w;
}

void compression(bool quick) {
  const double side = 70.1; // about 10,000 discs with the scene's radius distribution
  const hf::dem::Packing pk =
      hf::dem::generate_packing(hf::dem::borehole_rock_params(side, 0.0, 5));
  hf::dem::ContactLaw law;
  law.modulus = 1.0e6;
  law.ks_over_kn = 0.5;
  law.damping_ratio = 0.2;
  law.friction = 0.5;
  System sys(hf::dem::Particles::from_discs(pk.x, pk.y, pk.r, 2.6), law);
  // Confined by servo walls at a stress of 1e-3 of the modulus, then compressed slowly from the
  // top: the top wall moves a hundredth of the smallest radius per thousand steps.
  auto servo = [&](hf::dem::Wall w) {
    w.mode = hf::dem::WallMode::Servo;
    w.target_stress = 1e-3 * law.modulus;
    w.length = side;
    w.max_speed = 0.5;
    return w;
  };
  sys.add_wall(wall(0.0, 0.0, 0.0, 1.0));
  sys.add_wall(servo(wall(0.0, 0.0, 1.0, 0.0)));
  sys.add_wall(servo(wall(side, 0.0, -1.0, 0.0)));
  sys.add_wall(servo(wall(0.0, side, 0.0, -1.0)));
  sys.step(quick ? 2000 : 5000);
  hf::dem::Wall& top = sys.walls()[3];
  top.mode = hf::dem::WallMode::Velocity;
  top.vx = 0.0;
  top.vy = -1e-3 / (1000.0 * sys.time_step());
  const Timing t = time_blocks(sys, quick ? 3 : 7, quick ? 400 : 2000, [](System&) {});
  std::printf(
      "{\"case\": \"compression_10k\", \"particles\": %zu, \"threads\": 1, \"steps\": %lld, "
      "\"particle_steps_per_s\": %.4g, \"touching_pairs\": %zu, \"neighbor_rebuilds\": %zu}\n",
      sys.particles().size(), static_cast<long long>(t.steps), t.median_rate, sys.touching_pairs(),
      sys.neighbor_rebuilds());
  std::fflush(stdout);
}

void bonded_rock(bool quick) {
  const hf::dem::PackingParams pp = hf::dem::borehole_rock_params();
  const hf::dem::Packing pk = hf::dem::generate_packing(pp);
  hf::dem::ContactLaw law;
  law.modulus = 1.0e4;
  law.ks_over_kn = 0.5;
  law.damping_ratio = 0.1;
  law.friction = 0.5;
  hf::dem::SimulationParams prm;
  prm.local_damping = 0.1;
  System sys(hf::dem::Particles::from_discs(pk.x, pk.y, pk.r, 2.6), law, prm);
  hf::dem::BondParams bp;
  bp.modulus = 1.0e4;
  bp.ks_over_kn = 0.5;
  bp.tensile_strength = 10.0;
  bp.shear_strength = 30.0;
  sys.bond_close_pairs(bp, 1e-3);
  const double side = pp.width;
  sys.add_wall(wall(0.0, 0.0, 0.0, 1.0));
  sys.add_wall(wall(0.0, side, 0.0, -1.0));
  sys.add_wall(wall(0.0, 0.0, 1.0, 0.0));
  sys.add_wall(wall(side, 0.0, -1.0, 0.0));
  // Borehole pressure, raised block by block past the breakdown pressure (about T for a
  // non-penetrating fluid without confinement, Hubbert & Willis): radial force p 2 r on the
  // discs lining the hole.
  std::vector<std::size_t> lining;
  for (std::size_t i = 0; i < pk.x.size(); ++i)
    if (std::hypot(pk.x[i] - pp.hole_x, pk.y[i] - pp.hole_y) < pp.hole_radius + 2.0 * pk.r[i])
      lining.push_back(i);
  double pressure = 8.0;
  auto load = [&](System& s) {
    hf::dem::Particles& p = s.particles();
    for (std::size_t i : lining) {
      const double dx = p.x[i] - pp.hole_x, dy = p.y[i] - pp.hole_y, d = std::hypot(dx, dy);
      p.fx_fluid[i] = pressure * 2.0 * p.r[i] * dx / d;
      p.fy_fluid[i] = pressure * 2.0 * p.r[i] * dy / d;
    }
    pressure += 4.0;
  };
  const std::size_t bonds0 = sys.bonds().size();
  const Timing t = time_blocks(sys, quick ? 3 : 7, quick ? 400 : 2000, load);
  std::printf(
      "{\"case\": \"bonded_rock_7317\", \"particles\": %zu, \"threads\": 1, \"steps\": %lld, "
      "\"particle_steps_per_s\": %.4g, \"bonds\": %zu, \"bonds_broken\": %lld, "
      "\"tensile_breaks\": %lld}\n",
      sys.particles().size(), static_cast<long long>(t.steps), t.median_rate, bonds0,
      static_cast<long long>(sys.broken_bonds()),
      static_cast<long long>(std::count_if(sys.fracture_events().begin(),
                                           sys.fracture_events().end(),
                                           [](const hf::dem::FractureEvent& e) {
                                             return e.mode == hf::dem::FractureMode::Tensile;
                                           })));
  std::fflush(stdout);
}

// The usual single-size grid: cells as large as the largest pair reach, 3 x 3 cells per disc.
void classic_close_pairs(const hf::dem::Particles& p, double skin,
                         std::vector<std::uint64_t>& keys) {
  keys.clear();
  const std::size_t n = p.size();
  const double xmin = *std::min_element(p.x.begin(), p.x.end());
  const double ymin = *std::min_element(p.y.begin(), p.y.end());
  const double xmax = *std::max_element(p.x.begin(), p.x.end());
  const double ymax = *std::max_element(p.y.begin(), p.y.end());
  const double h = 2.0 * p.max_radius() + skin;
  const long ncx = static_cast<long>((xmax - xmin) / h) + 1,
             ncy = static_cast<long>((ymax - ymin) / h) + 1;
  std::vector<std::uint32_t> start(static_cast<std::size_t>(ncx * ncy) + 1, 0), cell(n), items(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = static_cast<std::uint32_t>(static_cast<long>((p.y[i] - ymin) / h) * ncx +
                                         static_cast<long>((p.x[i] - xmin) / h));
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) items[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
  for (std::size_t i = 0; i < n; ++i) {
    const long cx = static_cast<long>((p.x[i] - xmin) / h),
               cy = static_cast<long>((p.y[i] - ymin) / h);
    for (long y = std::max(0L, cy - 1); y <= std::min(ncy - 1, cy + 1); ++y)
      for (long x = std::max(0L, cx - 1); x <= std::min(ncx - 1, cx + 1); ++x) {
        const std::size_t c = static_cast<std::size_t>(y * ncx + x);
        for (std::uint32_t s = start[c]; s < start[c + 1]; ++s) {
          const std::uint32_t j = items[s];
          if (j <= i) continue;
          const double cut = p.r[i] + p.r[j] + skin;
          const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
          if (dx * dx + dy * dy < cut * cut)
            keys.push_back(hf::dem::pair_key(static_cast<std::uint32_t>(i), j));
        }
      }
  }
  std::sort(keys.begin(), keys.end());
}

template <class Build> double median_ms(int repeats, Build build) {
  std::vector<double> ms;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    build();
    ms.push_back(1e3 *
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

void neighbor_build(bool quick) {
  const hf::dem::Packing pk =
      hf::dem::generate_packing(hf::dem::borehole_rock_params(70.1, 0.0, 5));
  const hf::dem::Particles p = hf::dem::Particles::from_discs(pk.x, pk.y, pk.r, 2.6);
  const double skin = 0.3 * p.min_radius(); // the library's default
  std::vector<std::uint64_t> a, b;
  const int repeats = quick ? 5 : 21;
  const double ours = median_ms(repeats, [&] { hf::dem::find_close_pairs(p, skin, 0.0, a); });
  const double classic = median_ms(repeats, [&] { classic_close_pairs(p, skin, b); });
  std::printf(
      "{\"case\": \"neighbor_build_10k\", \"particles\": %zu, \"threads\": 1, \"steps\": %d, "
      "\"particle_steps_per_s\": %.4g, \"ms_per_build\": %.3f, \"classic_ms_per_build\": %.3f, "
      "\"pairs\": %zu, \"same_pairs\": %s}\n",
      p.size(), repeats, static_cast<double>(p.size()) / (1e-3 * ours), ours, classic, a.size(),
      a == b ? "true" : "false");
  std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
  bool quick = false;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[a], "--help") == 0) {
      std::printf("usage: dem_bench [--quick]\n");
      return 0;
    } else {
      std::fprintf(stderr, "usage: dem_bench [--quick]\n");
      return 2;
    }
  }
  compression(quick);
  bonded_rock(quick);
  neighbor_build(quick);
  return 0;
}
