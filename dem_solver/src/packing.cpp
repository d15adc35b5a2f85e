#include "hf/dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

#include "hf/dem/neighbor_grid.hpp"
#include "hf/dem/particles.hpp"
#include "hf/errors.hpp"
#include "hf/number_text.hpp"

namespace hf::dem {

PackingParams::Fault PackingParams::fault() const {
  if (!(width > 0.0 && height > 0.0)) return {"width", "and height must be > 0"};
  if (!(r_min > 0.0 && r_max >= r_min))
    return {"r_min", "and r_max need 0 < r_min <= r_max (got " + number_text(r_min) + ", " +
                         number_text(r_max) + ")"};
  if (2.0 * r_max > std::min(width, height))
    return {"r_max", number_text(r_max) + " is too large for the " + number_text(width) + " x " +
                         number_text(height) + " rectangle (more than half its shorter side)"};
  if (!(hole_radius >= 0.0)) return {"hole_radius", "must be >= 0"};
  if (max_failures < 1) return {"max_failures", "must be >= 1"};
  if (!(contact_tolerance >= 0.0)) return {"contact_tolerance", "must be >= 0"};
  // Filling takes time and memory by the disc; discs of radius r_min alone bound their count.
  const double most = width * height / (3.141592653589793 * r_min * r_min);
  if (!(most <= 1e8)) {
    std::ostringstream m;
    m << r_min << " in a " << width << " x " << height << " rectangle allows up to " << most
      << " discs, more than the 1e8 a packing may have";
    return {"r_min", m.str()};
  }
  return {};
}

void PackingParams::validate() const {
  const Fault f = fault();
  if (!f.name.empty()) throw UsageError("packing: " + f.name + " " + f.why);
}

namespace {

// xoshiro256** seeded by splitmix64: portable, so a seed means the same packing everywhere.
class Random {
public:
  explicit Random(std::uint64_t seed) {
    for (auto& s : s_) {
      seed += 0x9e3779b97f4a7c15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      s = z ^ (z >> 31);
    }
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  std::uint64_t s_[4];
};

// An obstacle a new disc of radius r must touch from outside: a disc (placed or the hole) or a
// boundary line of the rectangle.
struct Obstacle {
  bool line;
  double x, y;   // disc centre, or a point of the line
  double radius; // disc radius; unused for lines
  double nx, ny; // line normal towards the inside
  double gap;    // surface distance from the query point, for sorting
};

struct Point {
  double x, y;
};

// Centres at which a disc of radius r touches both a and b: intersections of their offset curves.
int tangent_positions(const Obstacle& a, const Obstacle& b, double r, Point out[2]) {
  if (a.line && b.line) {
    const double det = a.nx * b.ny - a.ny * b.nx;
    if (std::abs(det) < 1e-12) return 0;
    const double ca = a.nx * a.x + a.ny * a.y + r, cb = b.nx * b.x + b.ny * b.y + r;
    out[0] = {(ca * b.ny - cb * a.ny) / det, (a.nx * cb - b.nx * ca) / det};
    return 1;
  }
  if (a.line != b.line) {
    const Obstacle& l = a.line ? a : b;
    const Obstacle& c = a.line ? b : a;
    // Offset line: n . q = n . p + r; circle |q - c| = R + r.
    const double rho = c.radius + r;
    const double s = l.nx * (l.x - c.x) + l.ny * (l.y - c.y) + r; // signed distance of line from c
    if (std::abs(s) > rho) return 0;
    const double h = std::sqrt(rho * rho - s * s);
    const double fx = c.x + s * l.nx, fy = c.y + s * l.ny;
    out[0] = {fx - h * l.ny, fy + h * l.nx};
    out[1] = {fx + h * l.ny, fy - h * l.nx};
    return 2;
  }
  const double ra = a.radius + r, rb = b.radius + r;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double d2 = dx * dx + dy * dy;
  const double d = std::sqrt(d2);
  if (d > ra + rb || d < std::abs(ra - rb) || d == 0.0) return 0;
  const double along = (ra * ra - rb * rb + d2) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, ra * ra - along * along));
  const double ux = dx / d, uy = dy / d;
  const double mx = a.x + along * ux, my = a.y + along * uy;
  out[0] = {mx - h * uy, my + h * ux};
  out[1] = {mx + h * uy, my - h * ux};
  return 2;
}

class Filler {
public:
  explicit Filler(const PackingParams& prm)
      : prm_(prm), cell_(2.0 * prm.r_max), ncx_(static_cast<long>(prm.width / cell_) + 1),
        ncy_(static_cast<long>(prm.height / cell_) + 1),
        cells_(static_cast<std::size_t>(ncx_ * ncy_)) {
    lines_ = {Obstacle{true, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0},
              Obstacle{true, prm.width, 0.0, 0.0, -1.0, 0.0, 0.0},
              Obstacle{true, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0},
              Obstacle{true, 0.0, prm.height, 0.0, 0.0, -1.0, 0.0}};
  }

  // A point out of reach of two obstacles is not a failure: it lies in room the packing has not
  // grown into yet. Counted, such points ended the fill of a large rectangle, which at first has
  // obstacles only in its corners (width 140: one disc, width 150: none). They do not occur once
  // the rectangle is full, so a packing that filled before comes out the same, draw for draw.
  void fill(Random& rng) {
    constexpr long most_out_of_reach = 100000000; // in a row: nothing left to grow into
    int failures = 0;
    long out_of_reach = 0;
    while (failures < prm_.max_failures) {
      const double px = rng.uniform() * prm_.width, py = rng.uniform() * prm_.height;
      const double draw = draw_radius(rng.uniform());
      switch (try_insert(px, py, draw)) {
      case Insert::Placed:
        failures = 0, out_of_reach = 0;
        break;
      case Insert::NoRoom:
        ++failures, out_of_reach = 0;
        break;
      case Insert::OutOfReach:
        if (++out_of_reach >= most_out_of_reach) return;
        break;
      }
    }
  }

  std::vector<double> x, y, r;

private:
  double draw_radius(double u) const {
    const double a = prm_.size_exponent, lo = prm_.r_min, hi = prm_.r_max;
    if (hi == lo) return lo;
    if (std::abs(a - 1.0) < 1e-12) return lo * std::pow(hi / lo, u);
    const double e = 1.0 - a;
    return std::pow(std::pow(lo, e) + u * (std::pow(hi, e) - std::pow(lo, e)), 1.0 / e);
  }

  std::size_t cell_index(double px, double py) const {
    const long cx = std::clamp(static_cast<long>(px / cell_), 0L, ncx_ - 1);
    const long cy = std::clamp(static_cast<long>(py / cell_), 0L, ncy_ - 1);
    return static_cast<std::size_t>(cy * ncx_ + cx);
  }

  // Obstacles near (px, py) sorted by surface distance; returns false if the point is covered.
  bool gather(double px, double py, double reach) {
    near_.clear();
    const long cx0 = std::max(0L, static_cast<long>((px - reach) / cell_));
    const long cx1 = std::min(ncx_ - 1, static_cast<long>((px + reach) / cell_));
    const long cy0 = std::max(0L, static_cast<long>((py - reach) / cell_));
    const long cy1 = std::min(ncy_ - 1, static_cast<long>((py + reach) / cell_));
    for (long cy = cy0; cy <= cy1; ++cy)
      for (long cx = cx0; cx <= cx1; ++cx)
        for (std::uint32_t k : cells_[static_cast<std::size_t>(cy * ncx_ + cx)]) {
          const double gap = std::hypot(x[k] - px, y[k] - py) - r[k];
          if (gap < 0.0) return false;
          if (gap < reach) near_.push_back(Obstacle{false, x[k], y[k], r[k], 0.0, 0.0, gap});
        }
    if (prm_.hole_radius > 0.0) {
      const double gap = std::hypot(prm_.hole_x - px, prm_.hole_y - py) - prm_.hole_radius;
      if (gap < 0.0) return false;
      if (gap < reach)
        near_.push_back(Obstacle{false, prm_.hole_x, prm_.hole_y, prm_.hole_radius, 0.0, 0.0, gap});
    }
    for (Obstacle l : lines_) {
      l.gap = l.nx * (px - l.x) + l.ny * (py - l.y);
      if (l.gap < reach) near_.push_back(l);
    }
    std::sort(near_.begin(), near_.end(),
              [](const Obstacle& a, const Obstacle& b) { return a.gap < b.gap; });
    return true;
  }

  bool fits(double cx, double cy, double rad) const {
    const double eps = 1e-9 * rad;
    if (cx < rad - eps || cx > prm_.width - rad + eps || cy < rad - eps ||
        cy > prm_.height - rad + eps)
      return false;
    for (const Obstacle& o : near_) {
      if (o.line) continue;
      const double need = o.radius + rad - eps;
      const double dx = cx - o.x, dy = cy - o.y;
      if (dx * dx + dy * dy < need * need) return false;
    }
    return true;
  }

  // The valid position touching two of the nearest obstacles closest to (px, py), for radius rad.
  bool place(double px, double py, double rad, double max_shift, Point& best) const {
    constexpr std::size_t kNearest = 6;
    const std::size_t n = std::min(near_.size(), kNearest);
    double best_d2 = max_shift * max_shift;
    bool found = false;
    Point cand[2];
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) {
        const int m = tangent_positions(near_[a], near_[b], rad, cand);
        for (int k = 0; k < m; ++k) {
          const double d2 =
              (cand[k].x - px) * (cand[k].x - px) + (cand[k].y - py) * (cand[k].y - py);
          if (d2 < best_d2 && fits(cand[k].x, cand[k].y, rad)) {
            best_d2 = d2;
            best = cand[k];
            found = true;
          }
        }
      }
    return found;
  }

  enum class Insert { Placed, NoRoom, OutOfReach };
  Insert try_insert(double px, double py, double draw) {
    // Obstacles that can touch a disc within max_shift of the point are within reach of it.
    const double max_shift = 2.0 * prm_.r_max;
    if (!gather(px, py, max_shift + 2.0 * prm_.r_max)) return Insert::NoRoom; // covered
    if (near_.size() < 2) return Insert::OutOfReach;
    Point c{};
    // Shrink the draw until it fits, then grow it back by bisection to nearly fill the gap.
    double lo = 0.0, hi = draw;
    for (double rad = draw; rad >= prm_.r_min * (1.0 - 1e-12); rad *= 0.8) {
      if (place(px, py, rad, max_shift, c)) {
        lo = rad;
        break;
      }
      hi = rad;
    }
    if (lo == 0.0) {
      if (hi <= prm_.r_min || !place(px, py, prm_.r_min, max_shift, c)) return Insert::NoRoom;
      lo = prm_.r_min;
    }
    if (hi > lo) {
      Point trial{};
      for (int it = 0; it < 4; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (place(px, py, mid, max_shift, trial)) {
          lo = mid;
          c = trial;
        } else {
          hi = mid;
        }
      }
    }
    cells_[cell_index(c.x, c.y)].push_back(static_cast<std::uint32_t>(x.size()));
    x.push_back(c.x);
    y.push_back(c.y);
    r.push_back(lo);
    return Insert::Placed;
  }

  const PackingParams& prm_;
  double cell_;
  long ncx_, ncy_;
  std::vector<std::vector<std::uint32_t>> cells_;
  std::vector<Obstacle> lines_;
  std::vector<Obstacle> near_;
};

// Row-major order of cells about a mean diameter wide, so neighbours sit close in memory.
void sort_by_cells(Packing& pk) {
  const std::size_t n = pk.x.size();
  if (n == 0) return;
  const double mean_r = std::accumulate(pk.r.begin(), pk.r.end(), 0.0) / static_cast<double>(n);
  const double h = 4.0 * mean_r;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::size_t i) {
    return std::make_pair(static_cast<long>(pk.y[i] / h), static_cast<long>(pk.x[i] / h));
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  Packing sorted;
  for (std::size_t k : order) {
    sorted.x.push_back(pk.x[k]);
    sorted.y.push_back(pk.y[k]);
    sorted.r.push_back(pk.r[k]);
  }
  pk.x.swap(sorted.x);
  pk.y.swap(sorted.y);
  pk.r.swap(sorted.r);
}

} // namespace

namespace {

void packing_statistics_coordination(Packing& pk, double contact_tolerance) {
  if (pk.x.empty()) return;
  const Particles discs = Particles::from_discs(pk.x, pk.y, pk.r, 1.0);
  pk.coordination = 2.0 * static_cast<double>(pairs_within_gap(discs, contact_tolerance).size()) /
                    static_cast<double>(pk.x.size());
}

} // namespace

void packing_statistics(Packing& pk, double width, double height, double hole_radius,
                        double contact_tolerance) {
  double solid = 0.0;
  for (double rad : pk.r) solid += M_PI * rad * rad;
  pk.porosity = 1.0 - solid / (width * height - M_PI * hole_radius * hole_radius);
  packing_statistics_coordination(pk, contact_tolerance);
}

PackingParams borehole_rock_params(double side, double hole_radius, std::uint64_t seed) {
  PackingParams p;
  p.width = p.height = side;
  p.r_min = 0.1;
  p.r_max = 1.0;
  p.size_exponent = 0.55;
  p.hole_x = p.hole_y = 0.5 * side;
  p.hole_radius = hole_radius;
  p.seed = seed;
  return p;
}

Packing generate_packing(const PackingParams& params) {
  params.validate();
  Random rng(params.seed);
  Filler filler(params);
  filler.fill(rng);
  Packing pk;
  pk.x = std::move(filler.x);
  pk.y = std::move(filler.y);
  pk.r = std::move(filler.r);
  sort_by_cells(pk);
  packing_statistics(pk, params.width, params.height, params.hole_radius, params.contact_tolerance);
  return pk;
}

Packing crop_to_circle(const Packing& packing, double cx, double cy, double radius,
                       double contact_tolerance) {
  if (!(radius > 0.0)) throw UsageError("crop_to_circle: radius must be > 0");
  Packing out;
  for (std::size_t i = 0; i < packing.x.size(); ++i)
    if (std::hypot(packing.x[i] - cx, packing.y[i] - cy) + packing.r[i] <= radius) {
      out.x.push_back(packing.x[i]);
      out.y.push_back(packing.y[i]);
      out.r.push_back(packing.r[i]);
    }
  double solid = 0.0;
  for (double rad : out.r) solid += M_PI * rad * rad;
  out.porosity = 1.0 - solid / (M_PI * radius * radius);
  packing_statistics_coordination(out, contact_tolerance);
  return out;
}

Packing triangular_lattice(int nx, int ny, double r) {
  if (nx < 1 || ny < 1 || !(r > 0.0))
    throw UsageError("triangular lattice: need nx, ny >= 1, r > 0");
  Packing pk;
  const double row = std::sqrt(3.0) * r;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      pk.x.push_back(r + 2.0 * r * i + ((j & 1) ? r : 0.0));
      pk.y.push_back(r + row * j);
      pk.r.push_back(r);
    }
  const double width = 2.0 * r * nx + r, height = row * (ny - 1) + 2.0 * r;
  packing_statistics(pk, width, height, 0.0, 1e-9);
  return pk;
}

} // namespace hf::dem
