#include "simulation/world.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "simulation/random.h"

namespace cmap::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// ---- gradient noise ------------------------------------------------------------------------

uint32_t HashCell(int32_t x, int32_t y, uint32_t seed) {
  uint32_t h = seed ^ (uint32_t(x) * 0x8DA6B343u) ^ (uint32_t(y) * 0xD8163841u);
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  return h ^ (h >> 15);
}

double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// 16 unit gradients evenly spaced in angle: a table lookup instead of sin/cos per lattice
// point, which made generation trigonometry-bound.
struct GradientTable {
  double x[16], y[16];
  GradientTable() {
    for (int k = 0; k < 16; ++k) x[k] = std::cos(k * M_PI / 8), y[k] = std::sin(k * M_PI / 8);
  }
};

double GradientDot(int32_t ix, int32_t iy, double dx, double dy, uint32_t seed) {
  static const GradientTable table;  // immutable after first use: no state visible outside
  const uint32_t k = HashCell(ix, iy, seed) >> 28;
  return table.x[k] * dx + table.y[k] * dy;
}

// Perlin-style gradient noise in about [-0.7, 0.7], one lattice cell per unit.
double GradientNoise(double x, double y, uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int32_t ix = int32_t(fx), iy = int32_t(fy);
  const double dx = x - fx, dy = y - fy;
  const double u = Fade(dx), v = Fade(dy);
  const double n00 = GradientDot(ix, iy, dx, dy, seed);
  const double n10 = GradientDot(ix + 1, iy, dx - 1, dy, seed);
  const double n01 = GradientDot(ix, iy + 1, dx, dy - 1, seed);
  const double n11 = GradientDot(ix + 1, iy + 1, dx - 1, dy - 1, seed);
  return (1 - v) * ((1 - u) * n00 + u * n10) + v * ((1 - u) * n01 + u * n11);
}

double Fbm(double x, double y, double wavelength, int octaves, double persistence, uint32_t seed) {
  double sum = 0.0, amplitude = 1.0, frequency = 1.0 / wavelength;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * GradientNoise(x * frequency, y * frequency, seed + 977u * o);
    amplitude *= persistence;
    frequency *= 2.0;
  }
  return sum;
}

// A power-law sample in [lo, hi]: P(X > x) ~ x^-exponent, by inversion then rejection.
double PowerLaw(Rng& rng, double lo, double hi, double exponent) {
  for (;;) {
    const double x = lo * std::pow(1.0 - rng.Uniform(), -1.0 / exponent);
    if (x <= hi) return x;
  }
}

// ---- terrain -------------------------------------------------------------------------------

void AddNoise(const WorldOptions& o, uint32_t seed, Heightfield& h) {
  const auto& t = o.terrain;
  for (int j = 0; j <= h.cells_y; ++j)
    for (int i = 0; i <= h.cells_x; ++i) {
      const double x = h.VertexX(i), y = h.VertexY(j);
      const int v = h.VertexIndex(i, j);
      h.heights_m[v] += float(t.hill_amplitude_m *
                              Fbm(x, y, t.hill_wavelength_m, t.octaves, t.persistence, seed));
      // Regolith albedo varies slowly (maria vs highland patches) and a little at small scale.
      h.albedo[v] = float(o.regolith_albedo * (1.0 + 0.5 * Fbm(x, y, 60.0, 3, 0.5, seed + 1u) +
                                               0.15 * GradientNoise(x, y, seed + 2u)));
    }
}

// Simple fresh-crater profile in r' = r / R: a parabolic bowl inside, a rim, and ejecta whose
// height falls off as r'^-3 out to 3 R. Fresh craters also brighten the surface around them.
void AddCrater(Heightfield& h, const Eigen::Vector2d& c, double radius, double depth, double rim,
               double brightening) {
  const double reach = 3.0 * radius;
  const int i0 = std::max(0, int((c.x() - reach - h.origin_x_m) / h.resolution_m));
  const int i1 = std::min(h.cells_x, int((c.x() + reach - h.origin_x_m) / h.resolution_m) + 1);
  const int j0 = std::max(0, int((c.y() - reach - h.origin_y_m) / h.resolution_m));
  const int j1 = std::min(h.cells_y, int((c.y() + reach - h.origin_y_m) / h.resolution_m) + 1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double r = std::hypot(h.VertexX(i) - c.x(), h.VertexY(j) - c.y()) / radius;
      if (r >= 3.0) continue;
      const double dz = r < 1.0 ? rim + depth * (r * r - 1.0)
                                : rim * (std::pow(r, -3.0) - 1.0 / 27.0) * (27.0 / 26.0);
      const int v = h.VertexIndex(i, j);
      h.heights_m[v] += float(dz);
      if (r > 0.8) h.albedo[v] += float(brightening * std::exp(-2.0 * (r - 1.0)));
    }
}

int AddCraters(const WorldOptions& o, Rng& rng, Heightfield& h) {
  const auto& c = o.craters;
  const int count = int(std::lround(c.per_km2 * o.size_m * o.size_m * 1e-6));
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d center(rng.Uniform(-0.5, 0.5) * o.size_m,
                                 rng.Uniform(-0.5, 0.5) * o.size_m);
    const double radius = PowerLaw(rng, c.min_radius_m, c.max_radius_m, c.size_exponent);
    const double freshness = rng.Uniform(0.3, 1.0);  // degraded craters are shallower and dark
    const double depth = c.depth_to_diameter * 2.0 * radius * freshness;
    const double brightening = freshness > 0.8 ? 0.6 * o.regolith_albedo : 0.0;
    AddCrater(h, center, radius, depth, 0.25 * depth, brightening);
  }
  return count;
}

void CarveSkylight(const SkylightOptions& s, Heightfield& h) {
  for (int j = 0; j <= h.cells_y; ++j)
    for (int i = 0; i <= h.cells_x; ++i) {
      if (std::hypot(h.VertexX(i) - s.center_m.x(), h.VertexY(j) - s.center_m.y()) > s.radius_m)
        continue;
      const int v = h.VertexIndex(i, j);
      h.heights_m[v] -= float(s.depth_m);
      h.albedo[v] *= 0.5f;
    }
}

// ---- solids --------------------------------------------------------------------------------

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

bool BlocksCorridor(const Eigen::Vector2d& p, double radius,
                    const std::vector<Corridor>& corridors) {
  for (const auto& c : corridors)
    for (size_t k = 0; k + 1 < c.points_m.size(); ++k)
      if (DistanceToSegment(p, c.points_m[k], c.points_m[k + 1]) < c.half_width_m + radius)
        return true;
  return false;
}

Eigen::Matrix3f RotationZYX(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix()
      .cast<float>();
}

std::vector<Solid> MakeRocks(const WorldOptions& o, Rng& rng, const Heightfield& h,
                             const std::vector<Corridor>& corridors) {
  const auto& r = o.rocks;
  const int count = int(std::lround(r.per_100m2 * o.size_m * o.size_m / 100.0));
  std::vector<Solid> rocks;
  for (int k = 0; k < count; ++k) {
    const double diameter = PowerLaw(rng, r.min_diameter_m, r.max_diameter_m, r.size_exponent);
    const Eigen::Vector2d p(rng.Uniform(-0.5, 0.5) * (o.size_m - 2),
                            rng.Uniform(-0.5, 0.5) * (o.size_m - 2));
    Solid s;
    const double a = 0.5 * diameter;
    s.half_extent_m =
        Eigen::Vector3d(a, a * rng.Uniform(0.6, 1.0), a * rng.Uniform(0.35, 0.7)).cast<float>();
    s.R_world_solid =
        RotationZYX(rng.Uniform(0, 2 * M_PI), rng.Uniform(-0.25, 0.25), rng.Uniform(-0.25, 0.25));
    const float ground = SurfaceHeight(h, float(p.x()), float(p.y()));
    s.center_m = Eigen::Vector3f(float(p.x()), float(p.y()),
                                 ground + s.half_extent_m.z() * float(rng.Uniform(-0.3, 0.4)));
    s.albedo = float(rng.Uniform(1.2, 2.5) * o.regolith_albedo);
    const bool in_pit =
        o.skylight.enabled && (p - o.skylight.center_m).norm() < o.skylight.radius_m + a;
    if (in_pit || (diameter > r.drive_over_diameter_m && BlocksCorridor(p, a, corridors))) continue;
    rocks.push_back(s);
  }
  return rocks;
}

// Rests on the lowest of its four bottom corners, sinking into the higher ground.
Solid MakeReferenceBox(const ReferenceBoxOptions& b, const Heightfield& h) {
  Solid s;
  s.shape = SolidShape::kBox;
  s.half_extent_m = (0.5 * b.size_m).cast<float>();
  s.R_world_solid = RotationZYX(b.yaw_deg * kDegToRad, 0, 0);
  float ground = INFINITY;
  for (int corner = 0; corner < 4; ++corner) {
    const Eigen::Vector3f local(corner & 1 ? s.half_extent_m.x() : -s.half_extent_m.x(),
                                corner & 2 ? s.half_extent_m.y() : -s.half_extent_m.y(), 0);
    const Eigen::Vector3f w = s.R_world_solid * local;
    ground = std::min(
        ground, SurfaceHeight(h, float(b.center_m.x()) + w.x(), float(b.center_m.y()) + w.y()));
  }
  s.center_m =
      Eigen::Vector3f(float(b.center_m.x()), float(b.center_m.y()), ground + s.half_extent_m.z());
  s.albedo = 0.8f;  // a white box: the bright, unmistakable landmark of the paper's scene
  return s;
}

}  // namespace

Eigen::Vector3d WorldOptions::SunDirection() const {
  const double az = sun_azimuth_deg * kDegToRad, el = sun_elevation_deg * kDegToRad;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

bool WorldOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(size_m >= 10 && size_m <= 5000))
    return fail(fmt::format("world.size_m {} not in [10, 5000]", size_m));
  if (!(resolution_m >= 0.02 && resolution_m <= 5 && size_m / resolution_m <= 8192))
    return fail(fmt::format(
        "world.resolution_m {} must be in [0.02, 5] with at most 8192 cells a side", resolution_m));
  if (terrain.octaves < 1 || terrain.octaves > 16 ||
      !(terrain.persistence > 0 && terrain.persistence < 1) || !(terrain.hill_wavelength_m > 0) ||
      !(terrain.hill_amplitude_m >= 0))
    return fail(
        "world.terrain: octaves in [1, 16], persistence in (0, 1), wavelength > 0, amplitude >= 0");
  if (!(craters.per_km2 >= 0) || !(craters.min_radius_m > 0) ||
      !(craters.max_radius_m >= craters.min_radius_m) || !(craters.size_exponent > 0) ||
      !(craters.depth_to_diameter >= 0 && craters.depth_to_diameter < 1))
    return fail(
        "world.craters: per_km2 >= 0, 0 < min_radius_m <= max_radius_m, size_exponent > 0, "
        "depth_to_diameter in [0, 1)");
  if (!(rocks.per_100m2 >= 0 && rocks.per_100m2 <= 100) || !(rocks.min_diameter_m > 0) ||
      !(rocks.max_diameter_m >= rocks.min_diameter_m) || !(rocks.size_exponent > 0))
    return fail(
        "world.rocks: per_100m2 in [0, 100], 0 < min_diameter_m <= max_diameter_m, size_exponent > "
        "0");
  if (reference_box.enabled && !(reference_box.size_m.minCoeff() > 0))
    return fail("world.reference_box.size_m must be positive");
  if (skylight.enabled && !(skylight.radius_m > 0 && skylight.depth_m > 0))
    return fail("world.skylight: radius_m and depth_m must be positive");
  if (!(regolith_albedo > 0 && regolith_albedo < 0.6))
    return fail("world.regolith_albedo must be in (0, 0.6)");
  if (!(sun_elevation_deg > 0 && sun_elevation_deg <= 90))
    return fail("world.sun_elevation_deg must be in (0, 90]");
  return true;
}

World GenerateWorld(const WorldOptions& o, uint64_t seed, const std::vector<Corridor>& corridors) {
  assert(o.IsValid(nullptr));
  const int cells = int(std::lround(o.size_m / o.resolution_m));
  const float origin = float(-0.5 * cells * o.resolution_m);
  Heightfield h = Heightfield::Flat(origin, origin, float(o.resolution_m), cells, cells, 0.0f);
  Rng rng(DeriveSeed(seed, {0x776f726c64ull}));  // "world"
  AddNoise(o, uint32_t(rng.Next()), h);
  const int craters = AddCraters(o, rng, h);
  if (o.skylight.enabled) CarveSkylight(o.skylight, h);
  for (auto& a : h.albedo) a = std::clamp(a, 0.02f, 0.9f);
  std::vector<Solid> solids = MakeRocks(o, rng, h, corridors);
  const int rocks = int(solids.size());
  int box = -1;
  if (o.reference_box.enabled) {
    box = rocks;
    solids.push_back(MakeReferenceBox(o.reference_box, h));
  }
  return World{Scene(std::move(h), std::move(solids)), craters, rocks, box};
}

}  // namespace cmap::sim
