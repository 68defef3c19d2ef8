// The report's interactive 3-D view: the data it shows (the sampled global
// cloud and every robot's three trajectories) as one JavaScript statement
// `window.CMAP_SCENE = {...};`, and the viewer that draws it with three.js
// (Debian's libjs-three, r111: the global THREE and
// examples/js/controls/OrbitControls.js, loaded by the page before it).
//
// Coordinates are metres in the world frame minus `origin` (the cloud's or
// paths' centre), so float32 keeps millimetres on a kilometre-wide map.
// Points: base64 of little-endian float32 x y z and uint8 r g b per point;
// non-finite points are left out. Paths: at most max_path_points each
// (every k-th, the last always kept). Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "report/cloud_sample.h"
#include "report/robot_results.h"

namespace cmap::report {

std::string SceneScript(const std::vector<RobotResult>& robots,
                        const std::optional<CloudSample>& cloud, std::size_t max_path_points);

// The viewer: draws CMAP_SCENE into <canvas id="cloud-view"> with orbit
// controls (drag to turn, wheel to zoom, right-drag to pan) and the
// checkboxes with ids show-points, show-groundtruth, show-odometry,
// show-optimised; sets the canvas' data-rendered="true" after the first frame.
const char* ViewerScript();

// RFC 4648 base64 of `size` bytes.
std::string Base64(const void* data, std::size_t size);

}  // namespace cmap::report
