#include "simulation/scene.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace cmap::sim {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Tolerance on t (metres) when accepting a hit at a cell boundary, so that a ray through a
// shared edge or vertex cannot slip between two cells.
constexpr float kBoundaryEps = 1e-4f;
constexpr float kParallel = 1e-9f;
constexpr float kHugeInverse = 1e30f;

// Plane z = h00 + a u + b v of one terrain triangle, (u, v) in cell units.
struct TrianglePlane {
  float a, b;
};

// Interleaves the bits of (i, j): i in the even bits, j in the odd ones.
uint32_t SpreadBits(uint32_t v) {
  v &= 0xFFFF;
  v = (v | (v << 8)) & 0x00FF00FF;
  v = (v | (v << 4)) & 0x0F0F0F0F;
  v = (v | (v << 2)) & 0x33333333;
  return (v | (v << 1)) & 0x55555555;
}
uint32_t Morton(int i, int j) { return SpreadBits(uint32_t(i)) | (SpreadBits(uint32_t(j)) << 1); }

}  // namespace

struct Scene::Ray {
  Eigen::Vector3f o;
  Eigen::Vector3f d;  // unit
  float inv_dx;       // 1 / d.x, or kHugeInverse when parallel to x (keeps times finite)
  float inv_dy;
};

Heightfield Heightfield::Flat(float origin_x_m, float origin_y_m, float resolution_m, int cells_x,
                              int cells_y, float albedo) {
  Heightfield h;
  h.origin_x_m = origin_x_m;
  h.origin_y_m = origin_y_m;
  h.resolution_m = resolution_m;
  h.cells_x = cells_x;
  h.cells_y = cells_y;
  const size_t n = size_t(cells_x + 1) * size_t(cells_y + 1);
  h.heights_m.assign(n, 0.0f);
  h.albedo.assign(n, albedo);
  return h;
}

Scene::Scene(Heightfield terrain, std::vector<Solid> solids)
    : terrain_(std::move(terrain)), solids_(std::move(solids)) {
  assert(terrain_.cells_x > 0 && terrain_.cells_y > 0 && terrain_.resolution_m > 0.0f);
  assert(terrain_.cells_x <= 65536 && terrain_.cells_y <= 65536);  // 16-bit Morton coordinates
  assert(terrain_.heights_m.size() == size_t(terrain_.cells_x + 1) * (terrain_.cells_y + 1));
  assert(terrain_.albedo.size() == terrain_.heights_m.size());
  BuildSolidLists();
  BuildMaxPyramid();
}

// Calls fn(cell_index) for every cell the solid's xy bounds overlap.
template <typename Fn>
static void ForEachCellOf(const Heightfield& t, const Solid& s, Fn fn) {
  const Eigen::AlignedBox3f box = s.Bounds();
  const float inv = 1.0f / t.resolution_m;
  const int i0 = std::max(0, int(std::floor((box.min().x() - t.origin_x_m) * inv)));
  const int j0 = std::max(0, int(std::floor((box.min().y() - t.origin_y_m) * inv)));
  const int i1 = std::min(t.cells_x - 1, int(std::floor((box.max().x() - t.origin_x_m) * inv)));
  const int j1 = std::min(t.cells_y - 1, int(std::floor((box.max().y() - t.origin_y_m) * inv)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) fn(j * t.cells_x + i);
}

void Scene::BuildSolidLists() {
  const size_t cells = size_t(terrain_.cells_x) * terrain_.cells_y;
  cell_solid_begin_.assign(cells + 1, 0);
  for (const Solid& s : solids_)
    ForEachCellOf(terrain_, s, [&](int c) { ++cell_solid_begin_[c + 1]; });
  for (size_t c = 0; c < cells; ++c) cell_solid_begin_[c + 1] += cell_solid_begin_[c];
  cell_solids_.resize(cell_solid_begin_[cells]);
  std::vector<uint32_t> fill(cell_solid_begin_.begin(), cell_solid_begin_.end() - 1);
  for (uint32_t k = 0; k < solids_.size(); ++k)
    ForEachCellOf(terrain_, solids_[k], [&](int c) { cell_solids_[fill[c]++] = k; });
}

void Scene::BuildMaxPyramid() {
  int top = 0;
  while ((1 << top) < std::max(terrain_.cells_x, terrain_.cells_y)) ++top;
  const size_t side = size_t(1) << top;
  std::vector<float> base(side * side, -kInf);
  for (int j = 0; j < terrain_.cells_y; ++j)
    for (int i = 0; i < terrain_.cells_x; ++i)
      base[Morton(i, j)] = std::max({terrain_.Height(i, j), terrain_.Height(i + 1, j),
                                     terrain_.Height(i, j + 1), terrain_.Height(i + 1, j + 1)});
  for (const Solid& s : solids_) {
    const float top_z = s.Bounds().max().z();
    ForEachCellOf(terrain_, s, [&](int c) {
      float& m = base[Morton(c % terrain_.cells_x, c / terrain_.cells_x)];
      m = std::max(m, top_z);
    });
  }
  levels_.push_back(std::move(base));
  while (levels_.back().size() > 1) {
    const std::vector<float>& fine = levels_.back();
    std::vector<float> coarse(fine.size() / 4);
    for (size_t m = 0; m < coarse.size(); ++m)
      coarse[m] = std::max({fine[4 * m], fine[4 * m + 1], fine[4 * m + 2], fine[4 * m + 3]});
    levels_.push_back(std::move(coarse));
  }
}

bool Scene::CastRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_range_m,
                    RayHit* hit) const {
  // A huge finite inverse for axis-parallel rays keeps crossing times finite (they clamp to
  // the interval ends) without branches in the traversal.
  const Ray ray{origin, dir, std::abs(dir.x()) > kParallel ? 1.0f / dir.x() : kHugeInverse,
                std::abs(dir.y()) > kParallel ? 1.0f / dir.y() : kHugeInverse};
  float t0 = 0.0f, t1 = max_range_m;
  const float lo[2] = {terrain_.origin_x_m, terrain_.origin_y_m};
  const float hi[2] = {lo[0] + terrain_.cells_x * terrain_.resolution_m,
                       lo[1] + terrain_.cells_y * terrain_.resolution_m};
  for (int k = 0; k < 2; ++k) {
    const float inv = k == 0 ? ray.inv_dx : ray.inv_dy;
    if (inv == kHugeInverse) {
      if (origin[k] < lo[k] || origin[k] > hi[k]) return false;
      continue;
    }
    float ta = (lo[k] - origin[k]) * inv, tb = (hi[k] - origin[k]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return false;
  // Start at the smallest quadtree block holding the whole segment rather than at the root:
  // the blocks above it could never prune anything and cost ~4 visits per ray.
  const float inv_res = 1.0f / terrain_.resolution_m;
  auto cell = [&](float t, int k, int cells) {
    const float lo_k = k == 0 ? terrain_.origin_x_m : terrain_.origin_y_m;
    return std::clamp(int((origin[k] + dir[k] * t - lo_k) * inv_res), 0, cells - 1);
  };
  const int i0 = cell(t0, 0, terrain_.cells_x), i1 = cell(t1, 0, terrain_.cells_x);
  const int j0 = cell(t0, 1, terrain_.cells_y), j1 = cell(t1, 1, terrain_.cells_y);
  const unsigned differ = unsigned((i0 ^ i1) | (j0 ^ j1));
  const int level = differ == 0 ? 0 : 32 - __builtin_clz(differ);
  return Traverse(level, i0 >> level, j0 >> level, Morton(i0 >> level, j0 >> level), t0, t1, ray,
                  hit);
}

// Descends the max-height quadtree front to back: a block is skipped when the ray's lowest
// point over its interval [t0, t1] is above the block's maximum height. (Recursion measured
// ~25 % faster here than an explicit stack.)
bool Scene::Traverse(int level, int bi, int bj, uint32_t morton, float t0, float t1, const Ray& ray,
                     RayHit* hit) const {
  const float z_low = ray.o.z() + ray.d.z() * (ray.d.z() < 0.0f ? t1 : t0);
  if (z_low > levels_[level][morton]) return false;  // also every block outside the grid
  if (level == 0) return HitCell(bi, bj, t0, t1, ray, hit);
  const float child_size = float(1 << (level - 1)) * terrain_.resolution_m;
  const float xm = terrain_.origin_x_m + float(2 * bi + 1) * child_size;
  const float ym = terrain_.origin_y_m + float(2 * bj + 1) * child_size;
  const float tx = (xm - ray.o.x()) * ray.inv_dx, ty = (ym - ray.o.y()) * ray.inv_dy;
  const float split[4] = {t0, std::clamp(std::min(tx, ty), t0, t1),
                          std::clamp(std::max(tx, ty), t0, t1), t1};
  for (int k = 0; k < 3; ++k) {
    const float s0 = split[k], s1 = split[k + 1];
    if (!(s1 > s0)) continue;
    const float mid = 0.5f * (s0 + s1);
    const int dx = ray.o.x() + ray.d.x() * mid >= xm, dy = ray.o.y() + ray.d.y() * mid >= ym;
    if (Traverse(level - 1, 2 * bi + dx, 2 * bj + dy, 4 * morton + dx + 2 * dy, s0, s1, ray, hit))
      return true;
  }
  return false;
}

bool Scene::HitCell(int i, int j, float t0, float t1, const Ray& ray, RayHit* hit) const {
  RayHit best;
  best.range_m = kInf;
  HitTerrainCell(i, j, t0, t1, ray, &best);
  const int cell = j * terrain_.cells_x + i;
  for (uint32_t k = cell_solid_begin_[cell]; k < cell_solid_begin_[cell + 1]; ++k) {
    const Solid& s = solids_[cell_solids_[k]];
    float t;
    Eigen::Vector3f n;
    if (s.Intersect(ray.o, ray.d, std::max(0.0f, t0 - kBoundaryEps), t1 + kBoundaryEps, &t, &n) &&
        t < best.range_m) {
      best.range_m = t;
      best.normal = n;
      best.albedo = s.albedo;
      best.solid = static_cast<int>(cell_solids_[k]);
    }
  }
  if (std::isinf(best.range_m)) return false;
  best.point_m = ray.o + best.range_m * ray.d;
  if (best.solid < 0) best.albedo = AlbedoAt(best.point_m.x(), best.point_m.y());
  *hit = best;
  return true;
}

// Exact intersection with the cell's two triangles: for each triangle plane the height of the
// ray above it is linear in t, so the crossing is a single division.
bool Scene::HitTerrainCell(int i, int j, float t0, float t1, const Ray& ray, RayHit* hit) const {
  const float h00 = terrain_.Height(i, j), h10 = terrain_.Height(i + 1, j);
  const float h01 = terrain_.Height(i, j + 1), h11 = terrain_.Height(i + 1, j + 1);
  const float inv_res = 1.0f / terrain_.resolution_m;
  const float u0 = (ray.o.x() - terrain_.VertexX(i)) * inv_res, du = ray.d.x() * inv_res;
  const float v0 = (ray.o.y() - terrain_.VertexY(j)) * inv_res, dv = ray.d.y() * inv_res;
  const TrianglePlane planes[2] = {{h10 - h00, h11 - h10}, {h11 - h01, h01 - h00}};
  constexpr float kEdge = 1e-5f;
  bool found = false;
  for (int k = 0; k < 2; ++k) {
    const TrianglePlane& p = planes[k];
    const float f0 = ray.o.z() - h00 - p.a * u0 - p.b * v0;
    const float f1 = ray.d.z() - p.a * du - p.b * dv;
    if (!(f1 < 0.0f) || f0 < 0.0f) continue;  // moving away from, or starting under, the plane
    const float t = -f0 / f1;
    if (t < t0 - kBoundaryEps || t > t1 + kBoundaryEps || t >= hit->range_m) continue;
    const float u = u0 + du * t, v = v0 + dv * t;
    const bool inside = u >= -kEdge && v >= -kEdge && u <= 1 + kEdge && v <= 1 + kEdge &&
                        (k == 0 ? u >= v - kEdge : v >= u - kEdge);
    if (!inside) continue;
    hit->range_m = t;
    hit->normal = Eigen::Vector3f(-p.a * inv_res, -p.b * inv_res, 1.0f).normalized();
    hit->solid = -1;
    found = true;
  }
  return found;
}

bool Scene::LineOfSight(const Eigen::Vector3f& a, const Eigen::Vector3f& b) const {
  const Eigen::Vector3f d = b - a;
  const float length = d.norm();
  if (length < 1e-6f) return true;
  RayHit hit;
  return !CastRay(a, d / length, length, &hit);
}

bool Scene::Contains(float x_m, float y_m) const {
  const float x = x_m - terrain_.origin_x_m, y = y_m - terrain_.origin_y_m;
  return x >= 0 && y >= 0 && x <= terrain_.cells_x * terrain_.resolution_m &&
         y <= terrain_.cells_y * terrain_.resolution_m;
}

// Cell (i, j) and in-cell coordinates (u, v) of a point clamped into the grid.
static void Locate(const Heightfield& t, float x_m, float y_m, int* i, int* j, float* u, float* v) {
  const float fx = std::clamp((x_m - t.origin_x_m) / t.resolution_m, 0.0f, float(t.cells_x));
  const float fy = std::clamp((y_m - t.origin_y_m) / t.resolution_m, 0.0f, float(t.cells_y));
  *i = std::min(int(fx), t.cells_x - 1);
  *j = std::min(int(fy), t.cells_y - 1);
  *u = fx - *i;
  *v = fy - *j;
}

float SurfaceHeight(const Heightfield& t, float x_m, float y_m) {
  int i, j;
  float u, v;
  Locate(t, x_m, y_m, &i, &j, &u, &v);
  const float h00 = t.Height(i, j);
  if (u >= v)
    return h00 + (t.Height(i + 1, j) - h00) * u + (t.Height(i + 1, j + 1) - t.Height(i + 1, j)) * v;
  return h00 + (t.Height(i + 1, j + 1) - t.Height(i, j + 1)) * u + (t.Height(i, j + 1) - h00) * v;
}

float Scene::HeightAt(float x_m, float y_m) const { return SurfaceHeight(terrain_, x_m, y_m); }

Eigen::Vector3f Scene::NormalAt(float x_m, float y_m) const {
  int i, j;
  float u, v;
  Locate(terrain_, x_m, y_m, &i, &j, &u, &v);
  const float h00 = terrain_.Height(i, j), h10 = terrain_.Height(i + 1, j);
  const float h01 = terrain_.Height(i, j + 1), h11 = terrain_.Height(i + 1, j + 1);
  const float a = u >= v ? h10 - h00 : h11 - h01, b = u >= v ? h11 - h10 : h01 - h00;
  const float inv_res = 1.0f / terrain_.resolution_m;
  return Eigen::Vector3f(-a * inv_res, -b * inv_res, 1.0f).normalized();
}

float Scene::AlbedoAt(float x_m, float y_m) const {
  int i, j;
  float u, v;
  Locate(terrain_, x_m, y_m, &i, &j, &u, &v);
  const auto& a = terrain_.albedo;
  const float bottom =
      (1 - u) * a[terrain_.VertexIndex(i, j)] + u * a[terrain_.VertexIndex(i + 1, j)];
  const float top =
      (1 - u) * a[terrain_.VertexIndex(i, j + 1)] + u * a[terrain_.VertexIndex(i + 1, j + 1)];
  return (1 - v) * bottom + v * top;
}

}  // namespace cmap::sim
