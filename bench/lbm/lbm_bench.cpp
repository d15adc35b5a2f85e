// LBM speed: bulk lid-driven cavity against the machine's ceiling (a bare in-place update of nine
// arrays over the same memory), moving discs, and a fixed porous packing. One JSON object per line;
// each rate is the median of several repetitions, and each fraction the median of the ratios of
// the two rates repetition by repetition, the two kernels alternating (the machine is shared and
// noisy: a ratio within a pair of runs a second apart moves less than one of two medians).
#include "hf/lbm/lattice.hpp"

#include "count_argument.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <new>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace hf::lbm;
using Clock = std::chrono::steady_clock;

struct Options {
  bool quick = false;
  int repetitions = 9;
  std::string only; // run only this case (cavity, moving_discs, porous, porous_mask); all if empty
  int threads = 0;  // run only this thread count (any up to OpenMP's); 1 and 2 when 0
  int size = 0; // cavity: only this lattice size (1024 and 4096 when 0); moving_discs: this size
                // with the same density of discs; porous scenes: this size (1024 when 0)
  // How the porous scenes' compact steps reach other nodes' slots (LatticeParams::indexed_access).
  IndexedAccess access = IndexedAccess::Auto;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int steps_for(std::int64_t nodes, bool quick) {
  // About 1e8 node updates per repetition (1e7 when quick), at least 2 steps.
  const double target = quick ? 1e7 : 1e8;
  return std::max(2, static_cast<int>(target / double(nodes)));
}

template <typename T> const char* precision() {
  return sizeof(T) == 8 ? "double" : "float";
}

// Ceiling: every node reads and writes its nine values in place, 2 * 9 * sizeof(T) bytes per node,
// as the lattice itself does (one population array, AA pattern) over the same footprint.
template <typename T> struct Ceiling {
  std::size_t nodes;
  int threads;
  AlignedBuffer<T> buffer;

  // In huge pages, as the lattice's populations are.
  Ceiling(int n, int threads_)
      : nodes(std::size_t(n) * n), threads(threads_), buffer(9 * nodes, true) {
    T* f = buffer.data();
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < 9 * nodes; ++i) f[i] = T(1) / T(9);
  }

  void sweep(int steps) {
    T* __restrict p[9];
    for (int a = 0; a < 9; ++a) p[a] = buffer.data() + a * nodes;
    const auto count = static_cast<std::ptrdiff_t>(nodes);
    for (int s = 0; s < steps; ++s) {
#pragma omp parallel for simd schedule(static) num_threads(threads)
      for (std::ptrdiff_t i = 0; i < count; ++i) {
        T v[9];
        T sum = T(0);
        for (int a = 0; a < 9; ++a) {
          v[a] = p[a][i];
          sum += v[a];
        }
        for (int a = 0; a < 9; ++a) p[a][i] = v[a] + T(1e-7) * (sum - T(1));
      }
    }
  }
};

template <typename Fn> double seconds(Fn&& fn) {
  const auto start = Clock::now();
  fn();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void print(const std::string& fields) {
  std::printf("{%s}\n", fields.c_str());
  std::fflush(stdout);
}

// Rates of a kernel and of its reference (the ceiling, or the lattice a scene is measured
// against), and the median ratio of the two over the pairs of repetitions.
struct Paired {
  double mlups, reference, fraction;
};

// work: million updates per repetition of each; t, t_reference: seconds per repetition.
Paired paired(double work, const std::vector<double>& t, double work_reference,
              const std::vector<double>& t_reference) {
  std::vector<double> ratio;
  for (std::size_t r = 0; r < t.size(); ++r)
    ratio.push_back(work / t[r] / (work_reference / t_reference[r]));
  return {work / median(t), work_reference / median(t_reference), median(ratio)};
}

std::string common(const char* name, const char* prec, int threads, int nx, int ny,
                   const Paired& p) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "\"case\": \"%s\", \"precision\": \"%s\", \"threads\": %d, \"nx\": %d, \"ny\": %d, "
                "\"mlups\": %.1f, \"ceiling_mlups\": %.1f, \"fraction\": %.3f",
                name, prec, threads, nx, ny, p.mlups, p.reference, p.fraction);
  return buf;
}

LatticeParams bulk_params(int n, int threads) {
  LatticeParams p;
  p.nx = n;
  p.ny = n;
  p.tau = 0.6;
  p.threads = threads;
  return p;
}

// MLUPS (over the fluid nodes) of a scene and of its reference lattice, their repetitions
// alternating so both see the same machine load.
template <typename T>
Paired paired_mlups(Lattice<T>& scene, Lattice<T>& reference, const Options& o) {
  const int steps = steps_for(std::int64_t(scene.nx()) * scene.ny(), o.quick);
  scene.step(2);
  reference.step(2);
  std::vector<double> t_scene, t_reference;
  for (int r = 0; r < o.repetitions; ++r) {
    t_reference.push_back(seconds([&] { reference.step(steps); }));
    t_scene.push_back(seconds([&] { scene.step(steps); }));
  }
  return paired(double(scene.fluid_nodes()) * steps * 1e-6, t_scene,
                double(reference.fluid_nodes()) * steps * 1e-6, t_reference);
}

template <typename T> Lattice<T> cavity(int n, int threads) {
  Lattice<T> lat(bulk_params(n, threads));
  for (Side s : {Side::Left, Side::Right, Side::Bottom}) lat.set_boundary(s, {BoundaryKind::Wall});
  lat.set_boundary(Side::Top, {BoundaryKind::Wall, {0.05, 0.0}});
  return lat;
}

// The cavity and the ceiling alternate repetition by repetition so both see the same machine load.
template <typename T> void bulk(int n, int threads, const Options& o) {
  Lattice<T> lat = cavity<T>(n, threads);
  Ceiling<T> ceiling(n, threads);
  const int steps = steps_for(std::int64_t(n) * n, o.quick);
  lat.step(2);
  ceiling.sweep(2);
  std::vector<double> t_lattice, t_ceiling;
  for (int r = 0; r < o.repetitions; ++r) {
    t_ceiling.push_back(seconds([&] { ceiling.sweep(steps); }));
    t_lattice.push_back(seconds([&] { lat.step(steps); }));
  }
  const double updates = double(n) * n * steps * 1e-6;
  // Both footprints, so a reader sees the two kernels stream the same memory (at 1024^2 it is
  // partly cache-resident for both, at 4096^2 it is not).
  const double mb = 1e-6 * 9 * sizeof(T);
  char extra[128];
  std::snprintf(extra, sizeof extra, ", \"lattice_mb\": %.1f, \"ceiling_mb\": %.1f",
                mb * double(n + 2) * (n + 2), mb * double(n) * n);
  print(common("cavity", precision<T>(), threads, n, n,
               paired(updates, t_lattice, updates, t_ceiling)) +
        extra);
}

// A few thousand discs moving through a periodic 1024^2 box (or as many per node in another size);
// MLUPS per fluid node, against the bulk cavity rate of the same lattice.
template <typename T> void moving_discs(int threads, const Options& o) {
  const int n = o.size > 0 ? o.size : 1024;
  const int count = std::max(1, int(std::lround(3000.0 * n * n / (1024.0 * 1024.0))));
  Lattice<T> bulk_lattice = cavity<T>(n, threads);
  Lattice<T> lat(bulk_params(n, threads));
  std::mt19937 rng(7);
  // Speeds of DEM grains in lattice units are small; gaps of 4 nodes keep the discs apart for the
  // whole run, so no fluid pocket is pinched shut.
  std::uniform_real_distribution<double> pos(0.0, n), rad(3.0, 6.0), vel(-0.001, 0.001);
  std::vector<std::array<double, 3>> placed;
  auto image = [n](double d) { return d - n * std::round(d / n); };
  while (int(placed.size()) < count) {
    const double x = pos(rng), y = pos(rng), r = rad(rng);
    bool free = true;
    for (const auto& d : placed)
      if (std::hypot(image(d[0] - x), image(d[1] - y)) < d[2] + r + 4.0) {
        free = false;
        break;
      }
    if (!free) continue;
    placed.push_back({x, y, r});
    lat.add_disc(Disc{x, y, vel(rng), vel(rng), vel(rng) / r, r, false, Motion::Moving});
  }
  std::string line =
      common("moving_discs", precision<T>(), threads, n, n, paired_mlups(lat, bulk_lattice, o));
  char extra[128];
  std::snprintf(extra, sizeof extra, ", \"discs\": %d, \"fluid_fraction\": %.3f", count,
                double(lat.fluid_nodes()) / (double(n) * n));
  print(line + extra);
}

// A fixed packing of overlapping discs leaving a fluid fraction of about 0.2: the step cost
// relative to a full-lattice step should be at most 1.5 f. The discs are curved walls (Yu et al.
// 2003 links); with `mask` the same nodes are a static solid mask instead (plain bounce-back), as a
// porous medium read from an image would be.
template <typename T> void porous(int threads, bool mask, const Options& o) {
  const int n = o.size > 0 ? o.size : 1024;
  LatticeParams p = bulk_params(n, threads);
  p.body_force = {1e-6, 0.0};
  p.indexed_access = o.access;
  Lattice<T> full(p);
  Lattice<T> lat(p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0.0, n), rad(4.0, 10.0);
  const double target = 0.2;
  // 200 discs at a time on 1024^2, as many per node on other sizes.
  const int batch = std::max(1, int(std::lround(200.0 * n * n / (1024.0 * 1024.0))));
  while (double(lat.fluid_nodes()) / (double(n) * n) > target) {
    for (int m = 0; m < batch; ++m) lat.add_disc(Disc{pos(rng), pos(rng), 0, 0, 0, rad(rng)});
  }
  const int discs = lat.disc_count();
  if (mask) {
    std::vector<std::uint8_t> kind;
    lat.kind_field(kind);
    lat = Lattice<T>(p);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (kind[std::size_t(j) * n + i] != std::uint8_t(NodeKind::Fluid))
          lat.set_solid(i, j, true);
  }
  const double f = double(lat.fluid_nodes()) / (double(n) * n);
  const Paired rates = paired_mlups(lat, full, o);
  // Cost of a step relative to a full step: (fluid nodes / fluid rate) / (all nodes / full rate).
  const double cost = f / rates.fraction;
  std::string line = common(mask ? "porous_mask" : "porous", precision<T>(), threads, n, n, rates);
  char extra[200];
  std::snprintf(extra, sizeof extra,
                ", \"discs\": %d, \"fluid_fraction\": %.3f, \"step_cost_vs_full\": %.3f, "
                "\"cost_over_fluid_fraction\": %.2f, \"access\": \"%s\"",
                mask ? 0 : discs, f, cost, cost / f,
                !lat.stepped_compact()   ? "dense rows"
                : uses_gathers(o.access) ? "gathers"
                                         : "scalar");
  print(line + extra);
}

// The benchmark itself; main turns a failed allocation into a message.
int run(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      o.quick = true;
      o.repetitions = 3;
    } else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
      o.only = argv[++i];
      const char* cases[] = {"cavity", "moving_discs", "porous", "porous_mask"};
      if (std::none_of(std::begin(cases), std::end(cases),
                       [&](const char* c) { return o.only == c; })) {
        std::fprintf(stderr,
                     "lbm_bench: --only takes cavity, moving_discs, porous or porous_mask, got "
                     "'%s'\n",
                     o.only.c_str());
        return 2;
      }
    } else if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      o.threads = hf::bench::count_argument("lbm_bench", "--threads", argv[++i], 1);
    } else if (std::strcmp(argv[i], "--size") == 0 && i + 1 < argc) {
      // Below 64 nodes a side the moving discs' scene has no room for its discs.
      o.size = hf::bench::count_argument("lbm_bench", "--size", argv[++i], 64);
    } else if (std::strcmp(argv[i], "--access") == 0 && i + 1 < argc) {
      const std::string access = argv[++i];
      if (access == "gathers")
        o.access = IndexedAccess::Gathers;
      else if (access == "scalar")
        o.access = IndexedAccess::Scalar;
      else if (access != "auto") {
        std::fprintf(stderr, "lbm_bench: --access takes auto, gathers or scalar, got '%s'\n",
                     access.c_str());
        return 2;
      }
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf(
          "usage: lbm_bench [--quick] [--only cavity|moving_discs|porous|porous_mask] "
          "[--threads N] [--size N] [--access auto|gathers|scalar]\n"
          "  one JSON object per line: case, precision, threads, nx, ny, mlups, ceiling_mlups, "
          "fraction\n  --access: how the porous scenes' compact steps reach other nodes' slots "
          "(auto: gathers on Intel in an AVX-512 build, scalar otherwise)\n");
      return 0;
    } else {
      std::fprintf(stderr, "lbm_bench: unknown argument '%s' (try --help)\n", argv[i]);
      return 2;
    }
  }
  if (o.threads > omp_get_max_threads()) {
    std::fprintf(stderr, "lbm_bench: --threads %d is more than the %d OpenMP allows here\n",
                 o.threads, omp_get_max_threads());
    return 2;
  }
  // 1 and 2 threads, or the one asked for.
  std::vector<int> thread_counts;
  if (o.threads > 0)
    thread_counts = {o.threads};
  else
    for (int t = 1; t <= std::min(2, omp_get_max_threads()); ++t) thread_counts.push_back(t);
  std::vector<int> sizes = {1024};
  if (!o.quick) sizes.push_back(4096);
  if (o.size > 0) sizes = {o.size};
  auto wanted = [&](const char* name) { return o.only.empty() || o.only == name; };
  for (int n : sizes)
    for (int threads : thread_counts)
      if (wanted("cavity")) {
        bulk<double>(n, threads, o);
        bulk<float>(n, threads, o);
      }
  for (int threads : thread_counts) {
    if (wanted("moving_discs")) moving_discs<double>(threads, o);
    if (wanted("porous")) porous<double>(threads, false, o);
    if (wanted("porous_mask")) porous<double>(threads, true, o);
  }
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "lbm_bench: not enough memory for the lattices asked for (--size)\n");
    return 1;
  }
}
