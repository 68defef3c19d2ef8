// The procedural lunar world: options and the generator that turns them into a Scene.
//
// Terrain: multi-octave gradient noise (rolling, jagged regolith) plus craters whose radii
// follow a truncated power law, an optional lava-tube skylight (a pit with near-vertical
// walls), and an albedo texture (regolith variation, bright fresh-crater ejecta). Rocks:
// ellipsoids with a heavy-tailed (power-law) diameter distribution, many small and few large,
// kept off the robots' driving corridors when too big to drive over. The paper's reference
// box sits on the terrain. World frame: x east, y north, z up, metres, centred on (0, 0).
//
// Generation is deterministic for (options, seed, corridors); it allocates about
// 12 * (size_m / resolution_m)^2 bytes (docs/BENCHMARKS.md, Simulation, for its time).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "simulation/scene.h"

namespace cmap::sim {

struct TerrainOptions {
  double hill_amplitude_m = 3.0;     // amplitude of the lowest noise octave
  double hill_wavelength_m = 120.0;  // wavelength of the lowest octave
  int octaves = 8;
  double persistence = 0.5;  // amplitude ratio between successive octaves (higher = rougher)
};

struct CraterOptions {
  double per_km2 = 1500.0;  // craters of radius >= min_radius_m per square kilometre
  double min_radius_m = 1.0;
  double max_radius_m = 30.0;
  double size_exponent = 2.0;       // cumulative N(>r) ~ r^-size_exponent
  double depth_to_diameter = 0.15;  // for a fresh crater; older ones are shallower
};

struct RockOptions {
  double per_100m2 = 2.0;  // rocks of diameter >= min_diameter_m per 100 square metres
  double min_diameter_m = 0.15;
  double max_diameter_m = 2.5;
  double size_exponent = 2.5;          // cumulative N(>d) ~ d^-size_exponent (lunar surveys: ~2-3)
  double drive_over_diameter_m = 0.3;  // larger rocks are kept off the driving corridors
};

struct ReferenceBoxOptions {
  bool enabled = true;
  Eigen::Vector2d center_m = {5.0, 5.0};
  Eigen::Vector3d size_m = {1.0, 1.0, 1.0};
  double yaw_deg = 30.0;
};

struct SkylightOptions {
  bool enabled = false;
  Eigen::Vector2d center_m = {60.0, 60.0};
  double radius_m = 12.0;
  double depth_m = 20.0;
};

struct WorldOptions {
  double size_m = 400.0;  // side of the square world
  double resolution_m = 0.25;
  TerrainOptions terrain;
  CraterOptions craters;
  RockOptions rocks;
  ReferenceBoxOptions reference_box;
  SkylightOptions skylight;
  double regolith_albedo = 0.12;
  double sun_azimuth_deg = 135.0;   // from +x towards +y
  double sun_elevation_deg = 15.0;  // low sun as near the lunar poles

  // False with a readable message for out-of-range values.
  bool IsValid(std::string* error) const;
  Eigen::Vector3d SunDirection() const;  // unit, pointing towards the sun
};

// A driving corridor: a polyline (xy, metres) that a robot follows, and the half width of
// its footprint plus margin. Big rocks are not placed on it; the skylight must not touch it.
struct Corridor {
  std::vector<Eigen::Vector2d> points_m;
  double half_width_m = 1.0;
};

struct World {
  Scene scene;
  int num_craters = 0;
  int num_rocks = 0;
  int reference_box_solid = -1;  // index into scene.solids(), -1 without a box
};

// Builds the world. Options must be valid (checked).
World GenerateWorld(const WorldOptions& options, uint64_t seed,
                    const std::vector<Corridor>& corridors);

}  // namespace cmap::sim
