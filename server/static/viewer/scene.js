// What the page draws, as vertex arrays for the renderer: the cloud coloured by depth, gripper
// models, task frames and registered object meshes. Poses are the API's: 16 row-major numbers
// mapping a local frame into the cloud's (camera) frame.

/** The default gripper in its TCP frame (+z approach, +x closing, origin between the pads). */
export const GRIPPER = {
  maxWidth: 0.085,
  fingerThickness: 0.01,
  fingerDepth: 0.022,
  fingerLength: 0.045,
  fingerTipZ: 0.01,
  palmThickness: 0.02,
};

/** How far the pre-grasp sits behind the grasp along its -z (the server's pick motion). */
export const APPROACH_DISTANCE = 0.1;

/** Points within this distance of the table plane are its inliers (the server's RANSAC gate). */
export const TABLE_MARGIN = 0.008;

export function transform(pose, [x, y, z]) {
  return [
    pose[0] * x + pose[1] * y + pose[2] * z + pose[3],
    pose[4] * x + pose[5] * y + pose[6] * z + pose[7],
    pose[8] * x + pose[9] * y + pose[10] * z + pose[11],
  ];
}

/** The pose moved by `dz` along its own z axis. */
export function alongZ(pose, dz) {
  const out = pose.slice();
  out[3] += pose[2] * dz;
  out[7] += pose[6] * dz;
  out[11] += pose[10] * dz;
  return out;
}

// Polynomial fit of the Turbo colormap (Mikhailov, Google AI Blog 2019).
function turbo(t) {
  const x = Math.max(0, Math.min(1, t));
  const r = 0.1357 + x * (4.5974 - x * (42.3277 - x * (130.5887 - x * (150.5666 - x * 58.1375))));
  const g = 0.0914 + x * (2.1856 + x * (4.8052 - x * (14.0195 - x * (4.2109 + x * 2.7747))));
  const b = 0.1067 + x * (12.5925 - x * (60.1097 - x * (109.0745 - x * (88.5066 - x * 26.8183))));
  return [r, g, b].map((c) => Math.max(0, Math.min(1, c)));
}

/** Red (score 0) through yellow to green (score 1). */
export function scoreColor(score) {
  const s = Math.max(0, Math.min(1, Number.isFinite(score) ? score : 0));
  return s < 0.5 ? [1, s * 2, 0.1] : [2 - s * 2, 1, 0.1];
}

export function cssColor([r, g, b]) {
  return `rgb(${Math.round(r * 255)}, ${Math.round(g * 255)}, ${Math.round(b * 255)})`;
}

const REASON_PALETTE = [
  [0.95, 0.35, 0.35], [0.35, 0.6, 1], [1, 0.65, 0.2], [0.75, 0.45, 1],
  [0.3, 0.9, 0.85], [1, 0.45, 0.8], [0.7, 0.85, 0.3], [0.9, 0.9, 0.9],
];

/** One colour per rejection reason, by its position among the response's reasons. */
export function reasonColor(index) {
  return REASON_PALETTE[index % REASON_PALETTE.length];
}

/**
 * Per-point RGBA: depth (camera z) through Turbo, stretched over the 2nd to 98th percentile;
 * table inliers (within TABLE_MARGIN of `table`, or below it) dimmed to grey.
 */
export function cloudColors(points, table) {
  const n = points.length / 3;
  const colors = new Float32Array(n * 4);
  if (n === 0) return { colors, inliers: 0 };
  const depths = new Float32Array(n);
  for (let i = 0; i < n; i++) depths[i] = points[i * 3 + 2];
  const sorted = depths.filter(Number.isFinite).sort();
  const lo = sorted[Math.floor(sorted.length * 0.02)] ?? 0;
  const hi = sorted[Math.floor(sorted.length * 0.98)] ?? 1;
  const span = hi - lo || 1;
  const normal = table?.normal;
  const length = normal ? Math.hypot(...normal) || 1 : 1;
  let inliers = 0;
  for (let i = 0; i < n; i++) {
    let [r, g, b] = turbo((depths[i] - lo) / span);
    let alpha = 1;
    if (normal) {
      const p = [points[i * 3], points[i * 3 + 1], points[i * 3 + 2]];
      const distance = (normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2] + table.d) / length;
      if (distance <= TABLE_MARGIN) {
        inliers++;
        const grey = (r + g + b) / 3;
        [r, g, b] = [grey * 0.45, grey * 0.45, grey * 0.5];
        alpha = 0.6;
      }
    }
    colors.set([r, g, b, alpha], i * 4);
  }
  return { colors, inliers };
}

/** Bounding box of the finite points, or null. */
export function bounds(points) {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < points.length; i += 3) {
    if (!Number.isFinite(points[i] + points[i + 1] + points[i + 2])) continue;
    for (let k = 0; k < 3; k++) {
      min[k] = Math.min(min[k], points[i + k]);
      max[k] = Math.max(max[k], points[i + k]);
    }
  }
  return min[0] <= max[0] ? { min, max } : null;
}

// A light from over the viewer's shoulder: +z is into the scene, -y up.
const LIGHT = (() => {
  const l = [0.3, -0.6, -0.75];
  const n = Math.hypot(...l);
  return l.map((c) => c / n);
})();

/** Line and triangle vertices accumulated for two renderer layers. */
export class Shapes {
  constructor() {
    this.lines = [];
    this.lineColors = [];
    this.triangles = [];
    this.triangleColors = [];
  }

  line(a, b, color, alpha = 1) {
    this.lines.push(...a, ...b);
    this.lineColors.push(...color, alpha, ...color, alpha);
  }

  triangle(a, b, c, color, alpha = 1) {
    const u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    const v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    const n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    const length = Math.hypot(...n) || 1;
    // Two-sided: the face is lit by how squarely it faces the light, either way.
    const shade = 0.45 + 0.55 * Math.abs((n[0] * LIGHT[0] + n[1] * LIGHT[1] + n[2] * LIGHT[2]) / length);
    const rgb = color.map((c) => c * shade);
    this.triangles.push(...a, ...b, ...c);
    for (let k = 0; k < 3; k++) this.triangleColors.push(...rgb, alpha);
  }

  /** A box in a pose's local frame: `center`, `half` extents; filled, outlined or both. */
  box(pose, center, half, { fill = null, edges = null, alpha = 1 }) {
    const corners = [];
    for (let i = 0; i < 8; i++) {
      corners.push(
        transform(pose, [
          center[0] + (i & 1 ? half[0] : -half[0]),
          center[1] + (i & 2 ? half[1] : -half[1]),
          center[2] + (i & 4 ? half[2] : -half[2]),
        ]),
      );
    }
    if (edges) {
      for (const [a, b] of [
        [0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3],
        [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7],
      ]) {
        this.line(corners[a], corners[b], edges, alpha);
      }
    }
    if (fill) {
      for (const [a, b, c, d] of [
        [0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5],
      ]) {
        this.triangle(corners[a], corners[b], corners[c], fill, alpha);
        this.triangle(corners[a], corners[c], corners[d], fill, alpha);
      }
    }
  }

  /**
   * A parallel-jaw gripper at a TCP pose opened to `width`: two fingers, the palm, and the
   * approach stem behind the palm.
   */
  gripper(pose, width, style) {
    const g = GRIPPER;
    const w = Math.max(0, Math.min(g.maxWidth, Number.isFinite(width) ? width : g.maxWidth));
    const fingerZ = g.fingerTipZ - g.fingerLength / 2;
    const fingerHalf = [g.fingerThickness / 2, g.fingerDepth / 2, g.fingerLength / 2];
    const fingerX = w / 2 + g.fingerThickness / 2;
    this.box(pose, [-fingerX, 0, fingerZ], fingerHalf, style);
    this.box(pose, [fingerX, 0, fingerZ], fingerHalf, style);
    const palmFace = g.fingerTipZ - g.fingerLength;
    this.box(
      pose,
      [0, 0, palmFace - g.palmThickness / 2],
      [w / 2 + g.fingerThickness, g.fingerDepth / 2, g.palmThickness / 2],
      style,
    );
    const stem = 0.04;
    this.box(
      pose,
      [0, 0, palmFace - g.palmThickness - stem / 2],
      [0.004, 0.004, stem / 2],
      style,
    );
  }

  /** An arrow from `origin` along `direction` (normalized to `length`). */
  arrow(origin, direction, length, color) {
    const n = Math.hypot(...direction);
    if (!(n > 0)) return;
    const d = direction.map((c) => (c / n) * length);
    const tip = origin.map((c, k) => c + d[k]);
    this.line(origin, tip, color);
    // Two barbs in a plane through the shaft.
    const side = Math.abs(d[0]) < 0.9 * length ? [1, 0, 0] : [0, 1, 0];
    const s = [
      d[1] * side[2] - d[2] * side[1],
      d[2] * side[0] - d[0] * side[2],
      d[0] * side[1] - d[1] * side[0],
    ];
    const sn = Math.hypot(...s) || 1;
    for (const sign of [1, -1]) {
      const barb = tip.map((c, k) => c - d[k] * 0.2 + ((sign * s[k]) / sn) * length * 0.1);
      this.line(tip, barb, color);
    }
  }

  /** The edges of a triangle mesh at a pose. */
  meshEdges(pose, vertices, faces, color, alpha = 1) {
    const world = vertices.map((v) => transform(pose, v));
    const seen = new Set();
    for (const face of faces) {
      for (let k = 0; k < 3; k++) {
        const a = face[k];
        const b = face[(k + 1) % 3];
        const key = a < b ? `${a},${b}` : `${b},${a}`;
        if (seen.has(key)) continue;
        seen.add(key);
        this.line(world[a], world[b], color, alpha);
      }
    }
  }

  arrays() {
    return {
      lines: new Float32Array(this.lines),
      lineColors: new Float32Array(this.lineColors),
      triangles: new Float32Array(this.triangles),
      triangleColors: new Float32Array(this.triangleColors),
    };
  }
}
