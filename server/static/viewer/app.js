// The viewer's state and its calls to the public API: load a cloud, POST /plan, then /evaluate
// on the same cloud for each grasp's friction, and /register on request; draw what came back.

import { backProject, pngSize, readPcd, readPly, readPng16, toBase64 } from "/viewer/clouds.js";
import { renderGraspList, renderRejections, renderTask, renderTimings } from "/viewer/panels.js";
import { Renderer } from "/viewer/render.js";
import {
  APPROACH_DISTANCE,
  Shapes,
  alongZ,
  bounds,
  cloudColors,
  reasonColor,
  scoreColor,
  transform,
} from "/viewer/scene.js";

const $ = (id) => document.getElementById(id);

const EXAMPLES = {
  scene: { url: "/viewer/examples/scene.ply", name: "examples/scene.ply", task: "pick" },
  door_handle: {
    url: "/viewer/examples/door_handle.ply",
    name: "examples/functional/door_handle.ply",
    task: "door_handle",
  },
};

// Library model ids (and the task names the API accepts for them) → the mesh file served.
const OBJECT_MESHES = {
  door_lever: "door_lever",
  door_handle: "door_lever",
  drawer_pull: "drawer_pull",
  kettle: "kettle",
  kettle_handle: "kettle",
};

const HIGHLIGHT = [0.9, 0.35, 1];
const PLAN_MODEL = [0.3, 0.9, 1];
const REGISTER_MODEL = [1, 0.6, 0.2];

const state = {
  source: null, // { name, kind: "ply" | "pcd" | "png", bytes, base64 }
  depth: null, // decoded samples of a depth PNG
  points: new Float32Array(0),
  plan: null, // { request, response }
  evaluation: null,
  registration: null,
  selected: -1,
  shownReasons: new Set(),
  meshes: new Map(), // mesh id → { vertices, faces } | "loading"
};

let renderer = null;

/** An error as the server worded it, or a failure to reach it. */
class ApiError extends Error {}

/** The bearer token a server started with --auth-token-file wants, asked for on its first 401
 *  and kept for this tab only (sessionStorage), never in the page or the URL. */
const TOKEN_KEY = "graspd-token";

async function send(path, body) {
  const headers = { "content-type": "application/json" };
  const token = sessionStorage.getItem(TOKEN_KEY);
  if (token) headers.authorization = `Bearer ${token}`;
  try {
    return await fetch(path, { method: "POST", headers, body: JSON.stringify(body) });
  } catch (e) {
    throw new ApiError(`${path}: the server could not be reached (${e.message})`);
  }
}

async function post(path, body) {
  let response = await send(path, body);
  if (response.status === 401) {
    const token = window.prompt("This graspd requires a bearer token:");
    if (token) {
      sessionStorage.setItem(TOKEN_KEY, token.trim());
      response = await send(path, body);
    }
  }
  const text = await response.text();
  let json = null;
  try {
    json = JSON.parse(text);
  } catch {
    json = null;
  }
  if (!response.ok) {
    const error = json?.error;
    throw new ApiError(
      error
        ? `${path} → ${response.status} ${error.code}: ${error.message}`
        : `${path} → ${response.status} ${response.statusText}: ${text}`,
    );
  }
  if (json === null) throw new ApiError(`${path} → ${response.status}: the body is not JSON`);
  return json;
}

function showError(error) {
  const box = $("error");
  box.textContent = error instanceof Error ? error.message : String(error);
  box.hidden = false;
}

function clearError() {
  $("error").hidden = true;
  $("error").textContent = "";
}

function setStatus(text) {
  $("status").textContent = text;
}

function setBusy(busy) {
  document.body.dataset.state = busy ? "busy" : "idle";
  $("plan").disabled = busy || !state.source;
  $("register").disabled = busy || !state.source || $("task").value === "pick";
  $("load-example").disabled = busy;
  $("download").disabled = busy || !(state.plan || state.registration);
}

function depthIntrinsics() {
  const number = (id) => Number($(id).value);
  return {
    fx: number("fx"),
    fy: number("fy"),
    cx: number("cx"),
    cy: number("cy"),
    depth_scale: number("depth-scale"),
  };
}

/** The request's `cloud`: the file's own bytes in the encoding its kind names. */
function cloudField() {
  const { kind, bytes } = state.source;
  state.source.base64 ??= toBase64(bytes);
  if (kind === "ply") return { ply_b64: state.source.base64 };
  if (kind === "pcd") return { pcd_b64: state.source.base64 };
  const { width, height } = pngSize(bytes);
  return { depth: { png_b64: state.source.base64, width, height, ...depthIntrinsics() } };
}

async function pointsToDraw(source) {
  if (source.kind === "ply") return readPly(source.bytes);
  if (source.kind === "pcd") return readPcd(source.bytes);
  state.depth = await readPng16(source.bytes);
  return backProject(state.depth, depthIntrinsics());
}

async function setSource(source) {
  state.source = source;
  state.depth = null;
  state.plan = null;
  state.evaluation = null;
  state.registration = null;
  state.selected = -1;
  state.shownReasons = new Set();
  $("intrinsics").hidden = source.kind !== "png";
  let drawn = "";
  try {
    state.points = await pointsToDraw(source);
    drawn = `${state.points.length / 3} points drawn`;
  } catch (e) {
    state.points = new Float32Array(0);
    drawn = `not drawn (${e.message}); the server still parses it`;
  }
  $("cloud-info").textContent = `${source.name}, ${source.bytes.length} bytes: ${drawn}`;
  const box = bounds(state.points);
  if (box) renderer.camera.frame(box);
  refresh();
}

function kindOf(name) {
  const extension = name.toLowerCase().split(".").pop();
  if (["ply", "pcd", "png"].includes(extension)) return extension;
  return "ply";
}

async function loadExample() {
  const example = EXAMPLES[$("example").value];
  clearError();
  setBusy(true);
  try {
    const response = await fetch(example.url);
    if (!response.ok) throw new ApiError(`${example.url} → ${response.status}`);
    const bytes = new Uint8Array(await response.arrayBuffer());
    $("task").value = example.task;
    await setSource({ name: example.name, kind: "ply", bytes });
    setStatus(`loaded ${example.name}`);
  } catch (e) {
    showError(e);
  } finally {
    setBusy(false);
  }
}

async function loadFile(file) {
  clearError();
  setBusy(true);
  try {
    const bytes = new Uint8Array(await file.arrayBuffer());
    await setSource({ name: file.name, kind: kindOf(file.name), bytes });
    setStatus(`loaded ${file.name}`);
  } catch (e) {
    showError(e);
  } finally {
    setBusy(false);
  }
}

async function plan() {
  clearError();
  setBusy(true);
  state.plan = null;
  state.evaluation = null;
  state.selected = -1;
  setStatus("planning…");
  try {
    const request = {
      cloud: cloudField(),
      task: { kind: $("task").value },
      planner: $("planner").value,
      max_grasps: Number($("max-grasps").value),
      return_rejected: $("return-rejected").checked,
    };
    state.plan = { request, response: null };
    const response = await post("/plan", request);
    state.plan.response = response;
    state.selected = response.grasps.length ? 0 : -1;
    state.shownReasons = new Set(
      [...state.shownReasons].filter((r) => (response.rejected?.[r] ?? 0) > 0),
    );
    const m = response.model;
    setStatus(
      `${response.grasps.length} grasps of ${response.candidates} candidates by ` +
        `${m.name} ${m.version}${m.fallback ? " (fallback: no network loaded)" : ""}; ` +
        `${response.cloud.points_used} points used, ${response.cloud.table_inliers} table inliers`,
    );
    refresh();
    if ($("evaluate").checked && response.grasps.length) await evaluate(request.cloud, response);
  } catch (e) {
    showError(e);
    setStatus("");
  } finally {
    refresh();
    setBusy(false);
  }
}

/** Each grasp closed on the cloud: the friction coefficient force closure needs. */
async function evaluate(cloud, planned) {
  const request = {
    grasps: planned.grasps.map(({ pose, width, score }) => ({ pose, width, score })),
    cloud,
  };
  if (planned.table) request.table = planned.table;
  state.evaluation = { request, response: null };
  try {
    state.evaluation.response = await post("/evaluate", request);
  } catch (e) {
    showError(e);
  }
}

async function register() {
  clearError();
  setBusy(true);
  setStatus("registering…");
  try {
    const request = { cloud: cloudField(), model_id: $("task").value };
    state.registration = { request, response: null };
    const response = await post("/register", request);
    state.registration.response = response;
    setStatus(`registered ${response.model_id}: fitness ${response.fitness.toFixed(3)}`);
  } catch (e) {
    showError(e);
    setStatus("");
  } finally {
    refresh();
    setBusy(false);
  }
}

function download() {
  const record = {
    plan: state.plan,
    evaluate: state.evaluation,
    register: state.registration,
  };
  const blob = new Blob([JSON.stringify(record, null, 2)], { type: "application/json" });
  const url = URL.createObjectURL(blob);
  const link = document.createElement("a");
  link.href = url;
  link.download = "graspd-viewer.json";
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

function select(index) {
  state.selected = index;
  refresh();
}

/** The library mesh of a model id, fetched once; null until it has arrived (or if unknown). */
function mesh(modelId) {
  const id = OBJECT_MESHES[modelId];
  if (!id) return null;
  const cached = state.meshes.get(id);
  if (cached === "loading") return null;
  if (cached) return cached;
  state.meshes.set(id, "loading");
  fetch(`/viewer/objects/${id}.json`)
    .then((r) => {
      if (!r.ok) throw new ApiError(`/viewer/objects/${id}.json → ${r.status}`);
      return r.json();
    })
    .then((object) => {
      state.meshes.set(id, object.shape);
      refresh();
    })
    .catch((e) => {
      state.meshes.delete(id);
      showError(e);
    });
  return null;
}

function taskAxes(shapes, frame) {
  if (!frame) return;
  const { origin, force_direction: force, rotation_axis: axis } = frame;
  shapes.arrow(origin, force, 0.08, [1, 0.3, 0.3]);
  if (axis) {
    const n = Math.hypot(...axis) || 1;
    const a = axis.map((c) => (c / n) * 0.12);
    shapes.line(origin.map((c, k) => c - a[k]), origin.map((c, k) => c + a[k]), [0.35, 0.55, 1]);
    const normal = [
      axis[1] * force[2] - axis[2] * force[1],
      axis[2] * force[0] - axis[0] * force[2],
      axis[0] * force[1] - axis[1] * force[0],
    ];
    shapes.arrow(origin, normal, 0.05, [0.35, 1, 0.45]);
  }
}

function drawModel(shapes, modelId, pose, color) {
  const shape = pose && mesh(modelId);
  if (shape?.vertices && shape?.faces) shapes.meshEdges(pose, shape.vertices, shape.faces, color, 0.8);
}

function drawScene() {
  const response = state.plan?.response;
  const { colors, inliers } = cloudColors(state.points, response?.table);
  renderer.setLayer("cloud", "points", state.points, colors, { pointSize: 2.5, order: 0 });

  const shapes = new Shapes();
  const grasps = response?.grasps ?? [];
  grasps.forEach((g, i) => {
    if (i === state.selected) return;
    const color = scoreColor(g.score);
    shapes.gripper(g.pose, g.width, { fill: color, edges: color.map((c) => c * 0.5) });
  });
  const chosen = grasps[state.selected];
  if (chosen) {
    shapes.gripper(chosen.pose, chosen.width, { fill: HIGHLIGHT, edges: [1, 1, 1] });
    const pre = alongZ(chosen.pose, -APPROACH_DISTANCE);
    shapes.gripper(pre, chosen.width, { edges: HIGHLIGHT, alpha: 0.8 });
    const from = transform(pre, [0, 0, 0]);
    const to = transform(chosen.pose, [0, 0, 0]);
    shapes.arrow(from, to.map((c, k) => c - from[k]), APPROACH_DISTANCE, [1, 1, 1]);
  }
  const reasons = Object.keys(response?.rejected ?? {});
  for (const r of response?.rejected_grasps ?? []) {
    if (!state.shownReasons.has(r.reason)) continue;
    shapes.gripper(r.pose, r.width, { edges: reasonColor(reasons.indexOf(r.reason)), alpha: 0.9 });
  }
  taskAxes(shapes, response?.task_frame);
  drawModel(shapes, response?.registration?.model_id, response?.object_pose, PLAN_MODEL);
  const registered = state.registration?.response;
  if (registered) {
    drawModel(shapes, registered.model_id, registered.pose, REGISTER_MODEL);
    if (!response?.task_frame) taskAxes(shapes, registered.task_frame);
  }
  const a = shapes.arrays();
  renderer.setLayer("triangles", "triangles", a.triangles, a.triangleColors, { order: 1 });
  renderer.setLayer("lines", "lines", a.lines, a.lineColors, { order: 2 });
  return inliers;
}

function refresh() {
  const response = state.plan?.response;
  const inliers = drawScene();
  const grasps = response?.grasps ?? [];
  const summary = $("grasp-summary");
  if (!response) {
    summary.textContent = state.plan ? "no answer" : "no plan yet";
  } else if (grasps.length === 0) {
    const why = Object.entries(response.rejected ?? {})
      .filter(([, n]) => n > 0)
      .map(([reason, n]) => `${reason} ${n}`)
      .join(", ");
    summary.textContent =
      `no grasp returned: ${response.candidates} candidates` +
      (why ? `, rejected: ${why}` : "") +
      (response.no_task_frame_reason ? `; ${response.no_task_frame_reason}` : "");
  } else {
    summary.textContent =
      `${grasps.length} grasps, best first; selected #${state.selected + 1} (magenta, its ` +
      `pre-grasp ${APPROACH_DISTANCE * 100} cm back along the approach); ` +
      `${inliers} drawn points dimmed as table`;
  }
  renderGraspList($("grasp-list"), grasps, state.evaluation?.response?.verdicts, state.selected, select);
  renderRejections($("rejections"), response, state.shownReasons, (reason, on) => {
    if (on) state.shownReasons.add(reason);
    else state.shownReasons.delete(reason);
    drawScene();
  });
  renderTask($("task-info"), response, state.registration?.response);
  renderTimings($("timings"), [
    { title: "/plan", timings: response?.timings_ms },
    { title: "/evaluate", timings: state.evaluation?.response?.timings_ms },
    { title: "/register", timings: state.registration?.response?.timings_ms },
  ]);
}

/** Selects the grasp whose TCP is drawn nearest the click, within 24 pixels. */
function pick(at) {
  const grasps = state.plan?.response?.grasps ?? [];
  let best = -1;
  let bestDistance = 24;
  grasps.forEach((g, i) => {
    const p = renderer.project(g.position);
    if (!p) return;
    const d = Math.hypot(p[0] - at[0], p[1] - at[1]);
    if (d < bestDistance) {
      best = i;
      bestDistance = d;
    }
  });
  if (best >= 0) select(best);
}

function start() {
  try {
    renderer = new Renderer($("canvas"));
  } catch (e) {
    showError(e);
    return;
  }
  renderer.onClick = pick;
  $("load-example").addEventListener("click", loadExample);
  $("file").addEventListener("change", (e) => {
    const file = e.target.files?.[0];
    if (file) loadFile(file);
  });
  $("plan").addEventListener("click", plan);
  $("register").addEventListener("click", register);
  $("download").addEventListener("click", download);
  $("task").addEventListener("change", () => setBusy(false));
  for (const id of ["fx", "fy", "cx", "cy", "depth-scale"]) {
    $(id).addEventListener("change", () => {
      if (!state.depth) return;
      state.points = backProject(state.depth, depthIntrinsics());
      refresh();
    });
  }
  refresh();
  setBusy(false);
}

start();
