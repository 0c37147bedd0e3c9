// The viewer page: choose or drop a scan, watch it upload and reconstruct (cancel at any time),
// then look at the result and download its files. `?job=jobs/ID` opens an existing job.
import { Code, ConnectError } from "@connectrpc/connect";
import * as THREE from "three";
import type { Color } from "three";
import { readArtifact } from "./artifacts.js";
import { saveToken, savedToken, serviceClient } from "./client.js";
import { describeError } from "./errors.js";
import { type Duration } from "@bufbuild/protobuf/wkt";
import { ArtifactKind, type Artifact, type Job, Job_State } from "./gen/primesh/v1/resources_pb.js";
import { parseLabelsPly } from "./labels_ply.js";
import { Legend, type Primitive } from "./legend.js";
import { SceneView, type ShapeMesh } from "./scene.js";
import { uploadFile } from "./upload.js";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const client = serviceClient();
const view = new SceneView($("viewport"));
const legend = new Legend($<HTMLOListElement>("legend"));

// What tests (and a curious user in the console) can read: the page's state and what it drew.
interface ViewerState {
  state: "idle" | "uploading" | "running" | "done" | "failed" | "cancelled" | "error";
  job?: string;
  error?: string;
  shapes?: { primitive: number; triangles: number }[];
  primitives?: Primitive[];
}
const exposed: ViewerState = { state: "idle" };
(window as unknown as { primeshViewer: ViewerState }).primeshViewer = exposed;

function setState(state: ViewerState["state"]): void {
  exposed.state = state;
  document.body.dataset.state = state;
}

// --- the token, entered once (kept in localStorage) -------------------------------------------
const tokenInput = $<HTMLInputElement>("token");
tokenInput.value = savedToken();
const showTokenState = () =>
  ($("token-state").textContent = savedToken() ? "token saved" : "no token");
showTokenState();
$<HTMLFormElement>("token-form").addEventListener("submit", (e) => {
  e.preventDefault();
  saveToken(tokenInput.value.trim());
  showTokenState();
});

// --- errors, in words ----------------------------------------------------------------------------
function showError(message: string | null): void {
  const box = $("error");
  box.hidden = message === null;
  box.textContent = message ?? "";
  if (message !== null) exposed.error = message;
}

// --- progress ------------------------------------------------------------------------------------
function bar(id: string, fraction: number): void {
  $(id).style.width = `${Math.round(Math.min(1, Math.max(0, fraction)) * 1000) / 10}%`;
}

function bytes(n: number): string {
  if (n < 1024) return `${n} B`;
  if (n < 1 << 20) return `${(n / 1024).toFixed(1)} KiB`;
  return `${(n / (1 << 20)).toFixed(1)} MiB`;
}

function seconds(d: Duration | undefined): number {
  return d ? Number(d.seconds) + d.nanos / 1e9 : 0;
}

function showJob(job: Job): void {
  $("job-name").textContent = job.name;
  $("job-state").textContent = Job_State[job.state];
  $("job-state").dataset.state = Job_State[job.state];
  const p = job.progress;
  const eta = p?.eta ? `, about ${Math.ceil(seconds(p.eta))} s left` : "";
  $("job-stage").textContent = p?.stage
    ? `${p.stage} ${Math.round(p.stageFraction * 100)} % (job ${Math.round(p.fraction * 100)} %${eta})`
    : job.state === Job_State.QUEUED ? "waiting in the queue" : "";
  bar("job-bar", job.state === Job_State.SUCCEEDED ? 1 : (p?.fraction ?? 0));
}

// --- one run: upload, job, result ----------------------------------------------------------------
interface Run {
  abort: AbortController;
  job?: string;
}
let running: Run | null = null;
const cancelButton = $<HTMLButtonElement>("cancel");

function reset(): void {
  showError(null);
  exposed.error = undefined;
  $("result").hidden = true;
  legend.clear();
  view.clear();
  bar("upload-bar", 0);
  bar("job-bar", 0);
  for (const id of ["upload-text", "job-name", "job-state", "job-stage"]) $(id).textContent = "";
}

async function run(file: File): Promise<void> {
  running?.abort.abort();
  reset();
  const current: Run = (running = { abort: new AbortController() });
  cancelButton.disabled = false;
  setState("uploading");
  let doing = `uploading ${file.name}`;
  try {
    const upload = await uploadFile(client, file, (sent, total, phase) => {
      bar("upload-bar", total ? sent / total : 0);
      $("upload-text").textContent = phase === "checksum"
        ? `${file.name}: computing its SHA-256`
        : `${file.name}: ${bytes(sent)} of ${bytes(total)}`;
    }, current.abort.signal);
    doing = "creating the job";
    const job = await client.createJob({ upload: upload.name }, { signal: current.abort.signal });
    await follow(job.name, current);
  } catch (error) {
    finishWithError(error, doing, current);
  }
}

async function follow(name: string, current: Run = (running = { abort: new AbortController() })) {
  current.job = name;
  cancelButton.disabled = false;
  exposed.job = name;
  history.replaceState(null, "", `?job=${encodeURIComponent(name)}`);
  setState("running");
  let doing = `watching ${name}`;
  try {
    let last: Job | undefined;
    for await (const job of client.watchJob({ name }, { signal: current.abort.signal })) {
      showJob(job);
      last = job;
    }
    cancelButton.disabled = true;
    if (!last) throw new Error("the job stream ended without a snapshot");
    if (last.state === Job_State.SUCCEEDED) {
      doing = "loading the result";
      await showResult(last);
      setState("done");
    } else if (last.state === Job_State.CANCELLED) {
      showError(`${name} was cancelled${last.error?.message ? `: ${last.error.message}` : ""}`);
      setState("cancelled");
    } else {
      const e = last.error;
      showError(`${name} failed: ${e ? `${Code[e.code] ?? e.code}: ${e.message}` : "no reason given"}`);
      setState("failed");
    }
  } catch (error) {
    finishWithError(error, doing, current);
  }
}

function finishWithError(error: unknown, doing: string, current: Run) {
  if (running !== current) return; // a newer run replaced this one
  cancelButton.disabled = true;
  if (current.abort.signal.aborted || (error instanceof ConnectError && error.code === Code.Canceled)) {
    showError(`${doing}: cancelled`);
    setState("cancelled");
    return;
  }
  showError(describeError(error, doing));
  setState("error");
}

cancelButton.addEventListener("click", async () => {
  if (!running) return;
  cancelButton.disabled = true;
  if (!running.job) {
    running.abort.abort(); // still uploading: stop sending
    return;
  }
  // The watch goes on and ends with the job's CANCELLED snapshot.
  try {
    await client.cancelJob({ name: running.job });
  } catch (error) {
    showError(describeError(error, `cancelling ${running.job}`));
  }
});

// --- the result ----------------------------------------------------------------------------------
async function showResult(job: Job): Promise<void> {
  const artifacts = job.result?.artifacts ?? [];
  const has = (kind: ArtifactKind) => artifacts.some((a) => a.kind === kind);
  const [result, primitivesJson] = await Promise.all([
    client.getJobResult({ name: job.name }),
    readArtifact(client, job.name, ArtifactKind.PRIMITIVES),
  ]);
  const primitives = (JSON.parse(new TextDecoder().decode(primitivesJson)) as { primitives: Primitive[] }).primitives;
  let shapes: ShapeMesh[] = [];
  if (has(ArtifactKind.MESH_GLB)) {
    shapes = await view.showMesh(await readArtifact(client, job.name, ArtifactKind.MESH_GLB));
  }
  if (result.curves) view.showCurves(result.curves);
  // A shape's colour is its region's in mesh.glb; a shape with no region (not meshed) gets one
  // of its own, so its points and its legend row still match.
  const colors = new Map<number, Color>(shapes.map((s) => [s.primitive, s.color]));
  for (const p of primitives) {
    if (!colors.has(p.id)) colors.set(p.id, new THREE.Color().setHSL((p.id * 0.618034) % 1, 0.55, 0.6));
  }
  const triangles = new Map<number, number>();
  for (const s of shapes) triangles.set(s.primitive, (triangles.get(s.primitive) ?? 0) + s.triangles);
  legend.show(primitives, colors, triangles);
  exposed.shapes = shapes.map((s) => ({ primitive: s.primitive, triangles: s.triangles }));
  exposed.primitives = primitives;

  const s = result.summary ?? job.result!;
  $("summary").textContent =
    `${s.points} points (${s.outliers} outliers), ${s.primitives} shapes, ${s.curves} curves, ` +
    `mesh ${s.meshVertices} vertices / ${s.meshFaces} triangles, ` +
    `${seconds(s.totalDuration).toFixed(2)} s on ${s.threads} threads`;
  showDownloads(job.name, artifacts);
  $("result").hidden = false;

  // The point cloud is loaded the first time it is asked for (labels.ply can be large).
  const points = $<HTMLInputElement>("show-points");
  points.disabled = !has(ArtifactKind.LABELS);
  points.checked = false;
  points.onchange = async () => {
    if (points.checked && !points.dataset.loaded) {
      try {
        view.showPoints(parseLabelsPly(await readArtifact(client, job.name, ArtifactKind.LABELS)), colors);
        points.dataset.loaded = "1";
      } catch (error) {
        showError(describeError(error, "loading the point cloud"));
      }
    }
    view.setVisible("points", points.checked);
  };
  delete points.dataset.loaded;
}

function showDownloads(job: string, artifacts: Artifact[]): void {
  const box = $("downloads");
  box.replaceChildren();
  for (const artifact of artifacts) {
    const button = document.createElement("button");
    button.dataset.kind = ArtifactKind[artifact.kind];
    button.textContent = `${artifact.fileName} (${bytes(Number(artifact.sizeBytes))})`;
    button.addEventListener("click", async () => {
      button.disabled = true;
      try {
        const data = await readArtifact(client, job, artifact.kind, (got, total) =>
          (button.textContent = `${artifact.fileName} ${Math.round((100 * got) / Math.max(total, 1))} %`));
        const url = URL.createObjectURL(new Blob([data as BlobPart]));
        const a = Object.assign(document.createElement("a"), { href: url, download: artifact.fileName });
        document.body.append(a);
        a.click();
        a.remove();
        setTimeout(() => URL.revokeObjectURL(url), 60_000);
      } catch (error) {
        showError(describeError(error, `downloading ${artifact.fileName}`));
      } finally {
        button.disabled = false;
        button.textContent = `${artifact.fileName} (${bytes(Number(artifact.sizeBytes))})`;
      }
    });
    box.append(button);
  }
}

// --- highlight: legend ↔ mesh --------------------------------------------------------------------
legend.onHighlight = (primitive) => view.highlight(primitive);
view.onPick = (primitive, clicked) => {
  if (clicked) {
    legend.pin(primitive === legend.pinnedShape ? null : primitive);
    return;
  }
  legend.mark(primitive);
  view.highlight(primitive ?? legend.pinnedShape);
};

for (const layer of ["mesh", "curves", "markers"] as const) {
  const box = $<HTMLInputElement>(`show-${layer}`);
  box.addEventListener("change", () => view.setVisible(layer, box.checked));
}

// --- input: choose or drop a file ----------------------------------------------------------------
const fileInput = $<HTMLInputElement>("file");
fileInput.addEventListener("change", () => {
  const file = fileInput.files?.[0];
  if (file) void run(file);
  fileInput.value = "";
});
const drop = $("drop");
drop.addEventListener("dragover", (e) => {
  e.preventDefault();
  drop.classList.add("over");
});
drop.addEventListener("dragleave", () => drop.classList.remove("over"));
drop.addEventListener("drop", (e) => {
  e.preventDefault();
  drop.classList.remove("over");
  const file = e.dataTransfer?.files?.[0];
  if (file) void run(file);
});

const opened = new URLSearchParams(location.search).get("job");
if (opened) void follow(opened);
else setState("idle");
