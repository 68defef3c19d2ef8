// Scene: the simulated world (terrain heightfield + solids) and exact ray casting against it.
//
// The terrain is a regular grid of heights triangulated two triangles per cell (split along
// the cell diagonal from its (0,0) to its (1,1) corner); ray casts are exact against those
// triangles and against the analytic solids. Acceleration (why a scan of ~28k rays costs a few
// milliseconds): a max-height quadtree over the cells, whose leaves also hold the tops of the
// solids overlapping them, lets a ray skip every block it passes above; each leaf cell lists
// the solids overlapping it, so only those are tested.
//
// World frame: x east, y north, z up, metres. Points outside the grid have no terrain.
// A Scene is immutable after construction; all const methods are thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "simulation/solids.h"

namespace cmap::sim {

// Terrain heights and albedo at grid vertices (cells_x + 1) x (cells_y + 1), row-major in y:
// vertex (i, j) is at (origin_x_m + i * resolution_m, origin_y_m + j * resolution_m).
struct Heightfield {
  float origin_x_m = 0.0f;
  float origin_y_m = 0.0f;
  float resolution_m = 0.25f;
  int cells_x = 0;
  int cells_y = 0;
  std::vector<float> heights_m;  // per vertex
  std::vector<float> albedo;     // per vertex, diffuse reflectance in [0, 1]

  // A flat grid at height 0 with uniform albedo: the base the world generator edits.
  static Heightfield Flat(float origin_x_m, float origin_y_m, float resolution_m, int cells_x,
                          int cells_y, float albedo);
  int VertexIndex(int i, int j) const { return j * (cells_x + 1) + i; }
  float Height(int i, int j) const { return heights_m[VertexIndex(i, j)]; }
  float VertexX(int i) const { return origin_x_m + i * resolution_m; }
  float VertexY(int j) const { return origin_y_m + j * resolution_m; }
};

// The triangulated surface height at (x, y), clamped into the grid (the same surface that
// Scene::CastRay intersects).
float SurfaceHeight(const Heightfield& terrain, float x_m, float y_m);

struct RayHit {
  float range_m = 0.0f;  // distance from the origin along the unit direction
  Eigen::Vector3f point_m = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // unit, facing the ray
  float albedo = 0.0f;
  int solid = -1;  // index into solids(), or -1 for the terrain
};

class Scene {
 public:
  // Takes the terrain and solids by value and builds the acceleration structures.
  // The heightfield must have at least one cell and consistent vector sizes (checked).
  Scene(Heightfield terrain, std::vector<Solid> solids);

  // Nearest surface hit along origin + t * dir for t in (0, max_range_m]; `dir` must be a
  // unit vector. False when nothing is hit within range (including leaving the grid).
  bool CastRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_range_m,
               RayHit* hit) const;
  // True when nothing blocks the segment from `a` to `b` (terrain or solids).
  bool LineOfSight(const Eigen::Vector3f& a, const Eigen::Vector3f& b) const;

  // The triangulated terrain surface height and its upward unit normal at (x, y); the point
  // is clamped into the grid.
  float HeightAt(float x_m, float y_m) const;
  Eigen::Vector3f NormalAt(float x_m, float y_m) const;
  bool Contains(float x_m, float y_m) const;

  const Heightfield& terrain() const { return terrain_; }
  const std::vector<Solid>& solids() const { return solids_; }

 private:
  struct Ray;
  void BuildSolidLists();
  void BuildMaxPyramid();
  bool Traverse(int level, int bi, int bj, uint32_t morton, float t0, float t1, const Ray& ray,
                RayHit* hit) const;
  bool HitCell(int i, int j, float t0, float t1, const Ray& ray, RayHit* hit) const;
  bool HitTerrainCell(int i, int j, float t0, float t1, const Ray& ray, RayHit* hit) const;
  float AlbedoAt(float x_m, float y_m) const;

  Heightfield terrain_;
  std::vector<Solid> solids_;
  // Per cell (j * cells_x + i): solids overlapping it, as offsets into cell_solids_.
  std::vector<uint32_t> cell_solid_begin_;
  std::vector<uint32_t> cell_solids_;
  // levels_[L][Morton(bi, bj)]: max height over the 2^L x 2^L cell block (terrain and solids),
  // -inf outside the grid. Z-order keeps a node's four children in one cache line; a row-major
  // layout made the traversal memory-bound.
  std::vector<std::vector<float>> levels_;
};

}  // namespace cmap::sim
