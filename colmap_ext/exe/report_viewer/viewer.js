// The splat viewer of report.html. Bundled by esbuild (with three.js and Spark)
// into one classic script, because a report opened as file:// may not import
// ES modules or fetch() local files; the scene arrives as window.SALIENTGS_SCENE
// from a generated classic script beside it (see report_viewer.cc).
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { SparkRenderer, SplatMesh } from "@sparkjsdev/spark";

function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

// COLMAP's camera looks down +z with y down; three.js's looks down -z with y up.
// cam.R is cam_from_world (row-major), cam.t its translation.
function cameraFrame(cam) {
  const R = cam.R;
  const right = new THREE.Vector3(R[0], R[1], R[2]);
  const down = new THREE.Vector3(R[3], R[4], R[5]);
  const forward = new THREE.Vector3(R[6], R[7], R[8]);
  const t = new THREE.Vector3(cam.t[0], cam.t[1], cam.t[2]);
  const center = new THREE.Vector3(
    -(R[0] * t.x + R[3] * t.y + R[6] * t.z),
    -(R[1] * t.x + R[4] * t.y + R[7] * t.z),
    -(R[2] * t.x + R[5] * t.y + R[8] * t.z));
  return { right, down, forward, center };
}

export class ReportViewer {
  // container: an element that receives the canvas; data: window.SALIENTGS_SCENE.
  constructor(container, data) {
    this.data = data;
    const first = data.cameras[0];
    const aspect = first ? first.width / first.height : 4 / 3;
    const width = Math.min(container.clientWidth || 640, 720);
    const height = Math.round(width / aspect);
    // preserveDrawingBuffer: the picture stays readable (saving it, pixel checks) between frames.
    this.renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(width, height);
    this.renderer.setClearColor(new THREE.Color(data.background || "#000000"));
    container.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;

    this.scene = new THREE.Scene();
    this.scene.add(new SparkRenderer({ renderer: this.renderer, onDirty: () => this.requestFrame() }));
    this.camera = new THREE.PerspectiveCamera(50, width / height, 0.01 * data.radius, 100 * data.radius);
    this.camera.position.fromArray(data.center).add(new THREE.Vector3(0, 0, -2 * data.radius));
    this.makeControls(new THREE.Vector3().fromArray(data.center));

    this.mesh = new SplatMesh({ fileBytes: decodeBase64(data.splats), fileType: "splat" });
    this.scene.add(this.mesh);
    this.loaded = this.mesh.initialized.then(() => {
      this.canvas.dataset.splats = String(data.num_splats);
      this.requestFrame();
    });
    if (first) this.jumpTo(0);
  }

  // A frame is drawn only after a change (software WebGL would otherwise spend a core on an
  // unchanged picture): the controls moved, or Spark says its sort or data changed.
  requestFrame() {
    if (this.framePending) return;
    this.framePending = true;
    requestAnimationFrame(() => {
      this.framePending = false;
      this.renderer.render(this.scene, this.camera);
    });
  }

  // Orbit, pan and zoom about `target`, turning about the camera's up direction.
  makeControls(target) {
    if (this.controls) this.controls.dispose();
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = false;
    this.controls.target.copy(target);
    this.controls.addEventListener("change", () => this.requestFrame());
    this.controls.update();
    this.requestFrame();
  }

  // Puts the viewer's camera at data.cameras[index] (its pose and vertical field of view).
  jumpTo(index) {
    const cam = this.data.cameras[index];
    const f = cameraFrame(cam);
    this.camera.fov = THREE.MathUtils.radToDeg(2 * Math.atan(cam.height / (2 * cam.fy)));
    this.camera.updateProjectionMatrix();
    this.camera.position.copy(f.center);
    // The orbit's up is the photo's up (OrbitControls fixes it when made), so looking at a
    // target on the optical axis reproduces the pose exactly, roll included.
    this.camera.up.copy(f.down).negate();
    const toCenter = new THREE.Vector3().fromArray(this.data.center).sub(f.center);
    const depth = Math.max(toCenter.dot(f.forward), 0.1 * this.data.radius);
    this.makeControls(f.center.clone().addScaledVector(f.forward, depth));
    this.current = index;
    return cam;
  }
}

// Builds the viewer in `container` and wires the camera buttons (data-camera="index")
// and the photo beside it (an <img>, optional).
export function start(container, buttons, photo, caption) {
  const data = window.SALIENTGS_SCENE;
  if (!data) throw new Error("report_files/scene.js did not load: the viewer has no scene");
  const viewer = new ReportViewer(container, data);
  const show = (index) => {
    const cam = viewer.jumpTo(index);
    if (photo) photo.src = cam.photo;
    if (caption) caption.textContent = cam.name + (cam.held_out ? " (held out)" : " (training)");
    for (const b of buttons.querySelectorAll("button")) b.classList.toggle("active", Number(b.dataset.camera) === index);
  };
  for (const b of buttons.querySelectorAll("button")) b.addEventListener("click", () => show(Number(b.dataset.camera)));
  if (data.cameras.length) show(0);
  return viewer;
}
