// The 3-D viewer of scene.h, as the page's inline script. three.js r111
// (Debian bookworm's libjs-three): BufferGeometry.setAttribute, and
// vertexColors takes THREE.VertexColors (a boolean only from r113 on).
#include "report/scene.h"

namespace cmap::report {

const char* ViewerScript() {
  return R"JS(
(function () {
  'use strict';
  const data = window.CMAP_SCENE;
  const canvas = document.getElementById('cloud-view');
  const renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xf7f7f7);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 20000);
  camera.up.set(0, 0, 1);
  const groups = {points: new THREE.Group(), groundtruth: new THREE.Group(),
                  odometry: new THREE.Group(), optimised: new THREE.Group()};
  Object.values(groups).forEach(function (g) { scene.add(g); });
  const box = new THREE.Box3();

  function decode(base64, Type) {
    const text = atob(base64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  if (data.points.count > 0) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(decode(data.points.xyz, Float32Array), 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(decode(data.points.rgb, Uint8Array), 3, true));
    geometry.computeBoundingBox();
    box.union(geometry.boundingBox);
    const material = new THREE.PointsMaterial({size: 2, sizeAttenuation: false, vertexColors: THREE.VertexColors});
    groups.points.add(new THREE.Points(geometry, material));
  }
  data.paths.forEach(function (path) {
    if (path.xyz.length < 6) return;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(path.xyz, 3));
    geometry.computeBoundingBox();
    box.union(geometry.boundingBox);
    const material = path.kind === 'odometry'
        ? new THREE.LineDashedMaterial({color: path.colour, dashSize: 1.0, gapSize: 0.6})
        : new THREE.LineBasicMaterial({color: path.colour});
    const line = new THREE.Line(geometry, material);
    if (path.kind === 'odometry') line.computeLineDistances();
    groups[path.kind].add(line);
  });

  const centre = box.isEmpty() ? new THREE.Vector3() : box.getCenter(new THREE.Vector3());
  const size = box.isEmpty() ? 10 : Math.max(box.getSize(new THREE.Vector3()).length(), 1);
  camera.position.set(centre.x - 0.55 * size, centre.y - 0.55 * size, centre.z + 0.45 * size);
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.target.copy(centre);

  function render() { renderer.render(scene, camera); }
  function resize() {
    const width = canvas.clientWidth || 800, height = canvas.clientHeight || 500;
    renderer.setSize(width, height, false);
    camera.aspect = width / height;
    camera.updateProjectionMatrix();
    render();
  }
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);
  Object.keys(groups).forEach(function (kind) {
    const box = document.getElementById('show-' + kind);
    if (!box) return;
    box.addEventListener('change', function () { groups[kind].visible = box.checked; render(); });
  });
  controls.update();
  resize();
  canvas.dataset.rendered = 'true';
})();
)JS";
}

}  // namespace cmap::report
