// The parts of three.js the replay page's 3D view uses (src/replay3d.js), bundled by
// build.sh into one classic script that defines the global PG3 = {THREE, OrbitControls}:
// the page inlines it, so that it stays one file and fetches nothing.
import {
  AmbientLight, BoxGeometry, Color, CylinderGeometry, DirectionalLight, DoubleSide, ExtrudeGeometry,
  Group, Mesh, MeshBasicMaterial, MeshLambertMaterial, PerspectiveCamera, Quaternion, Scene, Shape,
  ShapeGeometry, SphereGeometry, Vector3, WebGLRenderer,
} from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

export const THREE = {
  AmbientLight, BoxGeometry, Color, CylinderGeometry, DirectionalLight, DoubleSide, ExtrudeGeometry,
  Group, Mesh, MeshBasicMaterial, MeshLambertMaterial, PerspectiveCamera, Quaternion, Scene, Shape,
  ShapeGeometry, SphereGeometry, Vector3, WebGLRenderer,
};
export { OrbitControls };
