// The 3D view: the mesh coloured by shape, the boundary curves over it, intersection and corner
// points marked, the labelled point cloud underneath (optional), orbit controls. Renders on demand
// (a change of view or highlight), not in a loop, so an idle page costs no CPU.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { DRACOLoader } from "three/addons/loaders/DRACOLoader.js";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { type Curves, Curves_PointKind } from "./gen/primesh/v1/resources_pb.js";
import type { LabelledPoints } from "./labels_ply.js";

export interface ShapeMesh {
  primitive: number; // the shape's id in primitives.json
  triangles: number;
  color: THREE.Color;
  mesh: THREE.Mesh;
}

const HIGHLIGHT = new THREE.Color(0xffffff);
const CURVE_COLOR = 0x1a1a1a;
const INTERSECTION_COLOR = 0xff8c00;
const CORNER_COLOR = 0xd00000;
const UNLABELLED = new THREE.Color(0x9a9a9a);

export class SceneView {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
  private readonly controls: OrbitControls;
  private readonly gltf = new GLTFLoader();
  private readonly content = new THREE.Group();
  private readonly layers = {
    mesh: new THREE.Group(),
    curves: new THREE.Group(),
    markers: new THREE.Group(),
    points: new THREE.Group(),
  };
  private shapes: ShapeMesh[] = [];
  private highlighted: number | null = null;
  private frame = 0;
  /** Called with the shape under the pointer (null when none), on hover and on click. */
  onPick: (primitive: number | null, clicked: boolean) => void = () => {};

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.appendChild(this.renderer.domElement);
    this.scene.background = new THREE.Color(0xf4f5f7);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x555566, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, 0.6, 1.4);
    this.camera.add(sun); // a headlight: every face the user looks at is lit
    this.scene.add(this.camera);
    // Scans are z-up (the scanner's frame).
    this.camera.up.set(0, 0, 1);
    for (const layer of Object.values(this.layers)) this.content.add(layer);
    this.layers.points.visible = false;
    this.scene.add(this.content);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener("change", () => this.requestRender());
    const draco = new DRACOLoader();
    draco.setDecoderPath("draco/");
    draco.setDecoderConfig({ type: "wasm" });
    this.gltf.setDRACOLoader(draco);
    new ResizeObserver(() => this.resize()).observe(container);
    this.listenForPicks();
    this.resize();
  }

  /** mesh.glb (one mesh primitive per shape, material `primitive_<id>`) into the view. */
  async showMesh(glb: Uint8Array): Promise<ShapeMesh[]> {
    const buffer = glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength) as ArrayBuffer;
    const loaded = await this.gltf.parseAsync(buffer, "");
    this.clearLayer(this.layers.mesh);
    this.shapes = [];
    loaded.scene.traverse((object) => {
      const mesh = object as THREE.Mesh;
      if (!mesh.isMesh) return;
      const source = mesh.material as THREE.MeshStandardMaterial;
      const match = /^primitive_(\d+)$/.exec(source.name ?? "");
      const color = source.color?.clone() ?? UNLABELLED.clone();
      // The GLB has no normals (shared curves must stay closed, and normals would split them):
      // smooth ones from the faces, and a material that lights both sides.
      mesh.geometry.computeVertexNormals();
      mesh.material = new THREE.MeshStandardMaterial({
        color, roughness: 0.85, metalness: 0, side: THREE.DoubleSide,
        // Pushed back a little so the curves on its boundary are drawn over it.
        polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
      });
      const index = mesh.geometry.index;
      const triangles = (index ? index.count : mesh.geometry.attributes.position.count) / 3;
      this.shapes.push({ primitive: match ? Number(match[1]) : -1, triangles, color, mesh });
    });
    this.layers.mesh.add(loaded.scene);
    this.fit();
    return this.shapes;
  }

  /** The boundary loops as lines; intersection and corner points as markers. */
  showCurves(curves: Curves): void {
    this.clearLayer(this.layers.curves);
    this.clearLayer(this.layers.markers);
    const p = curves.positions;
    const offsets = curves.curveOffsets;
    const segments: number[] = [];
    for (let c = 0; c + 1 < offsets.length; c++) {
      const [first, end] = [offsets[c], offsets[c + 1]];
      for (let i = first; i < end; i++) {
        const j = i + 1 < end ? i + 1 : first; // every curve is closed
        segments.push(p[3 * i], p[3 * i + 1], p[3 * i + 2], p[3 * j], p[3 * j + 1], p[3 * j + 2]);
      }
    }
    const lines = new THREE.BufferGeometry();
    lines.setAttribute("position", new THREE.Float32BufferAttribute(segments, 3));
    this.layers.curves.add(
      new THREE.LineSegments(lines, new THREE.LineBasicMaterial({ color: CURVE_COLOR })),
    );
    const marked = (kind: Curves_PointKind) => {
      const xyz: number[] = [];
      curves.pointKinds.forEach((k, i) => {
        if (k === kind) xyz.push(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      });
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(xyz, 3));
      return g;
    };
    const dot = (color: number, size: number) =>
      new THREE.PointsMaterial({ color, size, sizeAttenuation: false });
    const intersections = new THREE.Points(marked(Curves_PointKind.INTERSECTION), dot(INTERSECTION_COLOR, 3));
    const corners = new THREE.Points(marked(Curves_PointKind.CORNER), dot(CORNER_COLOR, 8));
    intersections.renderOrder = 1;
    corners.renderOrder = 2;
    this.layers.markers.add(intersections, corners);
    if (this.shapes.length === 0) this.fit();
    this.requestRender();
  }

  /** The input points, coloured by their shape (`colorOf`; grey when unassigned). */
  showPoints(points: LabelledPoints, colorOf: Map<number, THREE.Color>): void {
    this.clearLayer(this.layers.points);
    const colors = new Float32Array(points.labels.length * 3);
    points.labels.forEach((label, i) => (colorOf.get(label) ?? UNLABELLED).toArray(colors, 3 * i));
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(points.positions, 3));
    g.setAttribute("color", new THREE.BufferAttribute(colors, 3));
    const material = new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true });
    this.layers.points.add(new THREE.Points(g, material));
    this.requestRender();
  }

  setVisible(layer: keyof SceneView["layers"], visible: boolean): void {
    this.layers[layer].visible = visible;
    this.requestRender();
  }

  /** Shows one shape lit up (the others dimmed), or all as they are with null. */
  highlight(primitive: number | null): void {
    if (primitive === this.highlighted) return;
    this.highlighted = primitive;
    for (const shape of this.shapes) {
      const material = shape.mesh.material as THREE.MeshStandardMaterial;
      const on = shape.primitive === primitive;
      material.emissive.copy(on ? shape.color : new THREE.Color(0));
      material.emissiveIntensity = on ? 0.45 : 0;
      material.color.copy(primitive === null || on ? shape.color : shape.color.clone().lerp(HIGHLIGHT, 0.65));
    }
    this.requestRender();
  }

  clear(): void {
    for (const layer of Object.values(this.layers)) this.clearLayer(layer);
    this.shapes = [];
    this.highlighted = null;
    this.requestRender();
  }

  /** Frames everything shown, looking down at it from a corner. */
  fit(): void {
    const box = new THREE.Box3().setFromObject(this.content);
    if (box.isEmpty()) return;
    const center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-6);
    const distance = radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2));
    this.camera.position.copy(center).add(new THREE.Vector3(-0.55, -0.9, 0.75).normalize().multiplyScalar(distance));
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
    this.requestRender();
  }

  requestRender(): void {
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      this.renderer.render(this.scene, this.camera);
    });
  }

  private resize(): void {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  private listenForPicks(): void {
    const raycaster = new THREE.Raycaster();
    const pick = (event: PointerEvent): number | null => {
      const rect = this.renderer.domElement.getBoundingClientRect();
      const ndc = new THREE.Vector2(
        ((event.clientX - rect.left) / rect.width) * 2 - 1,
        -((event.clientY - rect.top) / rect.height) * 2 + 1,
      );
      raycaster.setFromCamera(ndc, this.camera);
      const hit = raycaster.intersectObjects(this.shapes.map((s) => s.mesh), false)[0];
      return hit ? (this.shapes.find((s) => s.mesh === hit.object)?.primitive ?? null) : null;
    };
    const canvas = this.renderer.domElement;
    let down: { x: number; y: number } | null = null;
    canvas.addEventListener("pointermove", (e) => {
      if (e.buttons === 0 && this.shapes.length > 0) this.onPick(pick(e), false);
    });
    canvas.addEventListener("pointerdown", (e) => (down = { x: e.clientX, y: e.clientY }));
    canvas.addEventListener("pointerup", (e) => {
      // A click, not the end of an orbit drag.
      if (down && Math.hypot(e.clientX - down.x, e.clientY - down.y) < 4) this.onPick(pick(e), true);
      down = null;
    });
    canvas.addEventListener("pointerleave", () => this.onPick(null, false));
  }

  private clearLayer(layer: THREE.Group): void {
    layer.traverse((o) => {
      const drawable = o as THREE.Mesh;
      drawable.geometry?.dispose();
      const m = drawable.material;
      if (m) (Array.isArray(m) ? m : [m]).forEach((x) => x.dispose());
    });
    layer.clear();
  }
}
