// A small WebGL2 renderer: named layers of points (round sprites), lines or triangles, each
// vertex with its own RGBA colour, seen through an orbit camera (drag: orbit, right or
// shift-drag: pan, wheel: zoom).

const VERTEX_SHADER = `#version 300 es
uniform mat4 u_view_projection;
uniform float u_point_size;
in vec3 a_position;
in vec4 a_color;
out vec4 v_color;
void main() {
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  gl_PointSize = u_point_size;
  v_color = a_color;
}`;

const FRAGMENT_SHADER = `#version 300 es
precision mediump float;
uniform bool u_round;
in vec4 v_color;
out vec4 color;
void main() {
  if (u_round) {
    vec2 d = gl_PointCoord - vec2(0.5);
    if (dot(d, d) > 0.25) discard;
  }
  color = v_color;
}`;

export const BACKGROUND = [0.09, 0.1, 0.12];

// The cloud is in the camera's optical frame (+z forward, +y down), so "up" on screen is -y and
// the initial eye sits on the sensor's side of the target, looking along +z.
const UP = [0, -1, 0];
const BACK = [0, 0, -1];
const RIGHT = [1, 0, 0];

function compile(gl, type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    throw new Error(`shader: ${gl.getShaderInfoLog(shader)}`);
  }
  return shader;
}

function program(gl) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, VERTEX_SHADER));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, FRAGMENT_SHADER));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) {
    throw new Error(`program: ${gl.getProgramInfoLog(p)}`);
  }
  return p;
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [
  a[1] * b[2] - a[2] * b[1],
  a[2] * b[0] - a[0] * b[2],
  a[0] * b[1] - a[1] * b[0],
];
const normalize = (a) => scale(a, 1 / (Math.hypot(a[0], a[1], a[2]) || 1));

// Column-major 4x4, as WebGL takes it.
function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  }
  return out;
}

function lookAt(eye, target, up) {
  const z = normalize(sub(eye, target));
  const x = normalize(cross(up, z));
  const y = cross(z, x);
  return new Float32Array([
    x[0], y[0], z[0], 0,
    x[1], y[1], z[1], 0,
    x[2], y[2], z[2], 0,
    -dot(x, eye), -dot(y, eye), -dot(z, eye), 1,
  ]);
}

function perspective(fovY, aspect, near, far) {
  const f = 1 / Math.tan(fovY / 2);
  return new Float32Array([
    f / aspect, 0, 0, 0,
    0, f, 0, 0,
    0, 0, (far + near) / (near - far), -1,
    0, 0, (2 * far * near) / (near - far), 0,
  ]);
}

/** Orbit camera about a target: yaw about the up axis, pitch towards it, distance. */
class OrbitCamera {
  constructor() {
    this.target = [0, 0, 0.6];
    this.distance = 0.6;
    this.yaw = 0;
    this.pitch = 0.3;
  }

  basis() {
    const cp = Math.cos(this.pitch);
    const back = add(
      add(scale(RIGHT, cp * Math.sin(this.yaw)), scale(UP, Math.sin(this.pitch))),
      scale(BACK, cp * Math.cos(this.yaw)),
    );
    const right = normalize(cross(UP, back));
    const up = cross(back, right);
    return { back, right, up };
  }

  eye() {
    return add(this.target, scale(this.basis().back, this.distance));
  }

  viewProjection(aspect) {
    const view = lookAt(this.eye(), this.target, UP);
    const projection = perspective(
      Math.PI / 4,
      aspect,
      this.distance * 0.01,
      this.distance * 100,
    );
    return multiply(projection, view);
  }

  orbit(dx, dy) {
    this.yaw -= dx * 0.008;
    this.pitch = Math.max(-1.55, Math.min(1.55, this.pitch + dy * 0.008));
  }

  pan(dx, dy, heightPx) {
    const { right, up } = this.basis();
    const perPixel = (2 * this.distance * Math.tan(Math.PI / 8)) / heightPx;
    this.target = add(
      this.target,
      add(scale(right, -dx * perPixel), scale(up, dy * perPixel)),
    );
  }

  zoom(delta) {
    this.distance = Math.max(0.02, Math.min(50, this.distance * Math.exp(delta * 0.001)));
  }

  /** Looks at the centre of `bounds` ({min, max}) from far enough to see all of it. */
  frame(bounds) {
    this.target = scale(add(bounds.min, bounds.max), 0.5);
    const radius = Math.hypot(...sub(bounds.max, bounds.min)) / 2;
    this.distance = Math.max(0.05, radius / Math.tan(Math.PI / 8)) * 0.85;
    this.yaw = 0;
    this.pitch = 0.3;
  }
}

export class Renderer {
  constructor(canvas) {
    // preserveDrawingBuffer keeps the last frame readable (screenshots, pixel checks).
    const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
    if (!gl) throw new Error("this browser has no WebGL2");
    this.canvas = canvas;
    this.gl = gl;
    this.program = program(gl);
    this.uniforms = {
      viewProjection: gl.getUniformLocation(this.program, "u_view_projection"),
      pointSize: gl.getUniformLocation(this.program, "u_point_size"),
      round: gl.getUniformLocation(this.program, "u_round"),
    };
    this.attributes = {
      position: gl.getAttribLocation(this.program, "a_position"),
      color: gl.getAttribLocation(this.program, "a_color"),
    };
    this.layers = new Map();
    this.camera = new OrbitCamera();
    this.pending = false;
    this.listen();
    new ResizeObserver(() => this.requestDraw()).observe(canvas);
  }

  /**
   * Replaces a layer. `kind` is "points", "lines" (vertex pairs) or "triangles" (triples);
   * `positions` holds xyz per vertex, `colors` rgba per vertex (both Float32Array).
   */
  setLayer(name, kind, positions, colors, { pointSize = 3, order = 0 } = {}) {
    this.removeLayer(name);
    const count = positions.length / 3;
    if (count === 0) {
      this.requestDraw();
      return;
    }
    const gl = this.gl;
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const buffers = [positions, colors].map((data, i) => {
      const buffer = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      const location = i === 0 ? this.attributes.position : this.attributes.color;
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, i === 0 ? 3 : 4, gl.FLOAT, false, 0, 0);
      return buffer;
    });
    gl.bindVertexArray(null);
    this.layers.set(name, { kind, vao, buffers, count, pointSize, order });
    this.requestDraw();
  }

  removeLayer(name) {
    const layer = this.layers.get(name);
    if (!layer) return;
    layer.buffers.forEach((b) => this.gl.deleteBuffer(b));
    this.gl.deleteVertexArray(layer.vao);
    this.layers.delete(name);
    this.requestDraw();
  }

  requestDraw() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.draw();
    });
  }

  draw() {
    const gl = this.gl;
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(this.canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(this.canvas.clientHeight * ratio));
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
    gl.viewport(0, 0, width, height);
    gl.clearColor(...BACKGROUND, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.useProgram(this.program);
    gl.uniformMatrix4fv(
      this.uniforms.viewProjection,
      false,
      this.camera.viewProjection(width / height),
    );
    const layers = [...this.layers.values()].sort((a, b) => a.order - b.order);
    for (const layer of layers) {
      gl.uniform1f(this.uniforms.pointSize, layer.pointSize * ratio);
      gl.uniform1i(this.uniforms.round, layer.kind === "points" ? 1 : 0);
      gl.bindVertexArray(layer.vao);
      const mode = { points: gl.POINTS, lines: gl.LINES, triangles: gl.TRIANGLES }[layer.kind];
      gl.drawArrays(mode, 0, layer.count);
    }
    gl.bindVertexArray(null);
  }

  /** Screen position (CSS pixels) of a point, or null when it is behind the eye. */
  project(point) {
    const m = this.camera.viewProjection(this.canvas.clientWidth / this.canvas.clientHeight);
    const [x, y, z] = point;
    const cx = m[0] * x + m[4] * y + m[8] * z + m[12];
    const cy = m[1] * x + m[5] * y + m[9] * z + m[13];
    const cw = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (cw <= 0) return null;
    return [
      ((cx / cw + 1) / 2) * this.canvas.clientWidth,
      ((1 - cy / cw) / 2) * this.canvas.clientHeight,
    ];
  }

  listen() {
    const canvas = this.canvas;
    let drag = null;
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("pointerdown", (e) => {
      drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey, moved: 0 };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x;
      const dy = e.clientY - drag.y;
      drag.moved += Math.abs(dx) + Math.abs(dy);
      drag.x = e.clientX;
      drag.y = e.clientY;
      if (drag.pan) this.camera.pan(dx, dy, canvas.clientHeight);
      else this.camera.orbit(dx, dy);
      this.requestDraw();
    });
    canvas.addEventListener("pointerup", (e) => {
      const wasClick = drag && drag.moved < 4;
      drag = null;
      if (wasClick && this.onClick) {
        const rect = canvas.getBoundingClientRect();
        this.onClick([e.clientX - rect.left, e.clientY - rect.top]);
      }
    });
    canvas.addEventListener(
      "wheel",
      (e) => {
        e.preventDefault();
        this.camera.zoom(e.deltaY);
        this.requestDraw();
      },
      { passive: false },
    );
  }
}
