// Cloud files as the page sends them and draws them. The server parses the bytes it is sent
// (the `cloud` field of /plan, /register, /evaluate carries the file itself); the page reads the
// same file only to draw its points, and a file it cannot read is still planned on.

/** Base64 of bytes, in chunks (String.fromCharCode takes a bounded argument list). */
export function toBase64(bytes) {
  let text = "";
  for (let i = 0; i < bytes.length; i += 0x8000) {
    text += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  }
  return btoa(text);
}

const decoder = new TextDecoder();

/** The header lines up to and including `last` (a predicate), and where the body starts. */
function header(bytes, isLast, limit = 65536) {
  const lines = [];
  let start = 0;
  for (let i = 0; i < Math.min(bytes.length, limit); i++) {
    if (bytes[i] !== 10) continue;
    const line = decoder.decode(bytes.subarray(start, i)).replace(/\r$/, "").trim();
    start = i + 1;
    lines.push(line);
    if (isLast(line)) return { lines, body: start };
  }
  throw new Error("no end of header in the first 64 KiB");
}

// Readers of one scalar at a byte offset, by PLY type name (PCD's TYPE+SIZE map onto these).
const SCALARS = {
  char: [1, (v, o) => v.getInt8(o)],
  uchar: [1, (v, o) => v.getUint8(o)],
  short: [2, (v, o, le) => v.getInt16(o, le)],
  ushort: [2, (v, o, le) => v.getUint16(o, le)],
  int: [4, (v, o, le) => v.getInt32(o, le)],
  uint: [4, (v, o, le) => v.getUint32(o, le)],
  float: [4, (v, o, le) => v.getFloat32(o, le)],
  double: [8, (v, o, le) => v.getFloat64(o, le)],
  long: [8, (v, o, le) => Number(v.getBigInt64(o, le))],
  ulong: [8, (v, o, le) => Number(v.getBigUint64(o, le))],
};
const PLY_ALIASES = {
  int8: "char", uint8: "uchar", int16: "short", uint16: "ushort",
  int32: "int", uint32: "uint", float32: "float", float64: "double",
};

function scalar(name) {
  const s = SCALARS[PLY_ALIASES[name] ?? name];
  if (!s) throw new Error(`unknown scalar type ${name}`);
  return s;
}

/** x, y, z of the vertices of a PLY file (ascii or binary, the vertex element first). */
export function readPly(bytes) {
  const { lines, body } = header(bytes, (l) => l === "end_header");
  if (lines[0] !== "ply") throw new Error("not a PLY file (no 'ply' magic)");
  let format = null;
  let vertices = null;
  let element = null;
  const properties = [];
  for (const line of lines) {
    const words = line.split(/\s+/);
    if (words[0] === "format") format = words[1];
    if (words[0] === "element") {
      if (element === null && words[1] !== "vertex") {
        throw new Error("the page draws PLY files whose first element is vertex");
      }
      element = words[1];
      if (element === "vertex") vertices = Number(words[2]);
    }
    if (words[0] === "property" && element === "vertex") {
      if (words[1] === "list") throw new Error("list properties on vertices are not drawn");
      properties.push({ type: words[1], name: words[2] });
    }
  }
  if (vertices === null) throw new Error("no vertex element");
  const index = ["x", "y", "z"].map((n) => properties.findIndex((p) => p.name === n));
  if (index.includes(-1)) throw new Error("vertices lack x, y or z");
  const out = new Float32Array(vertices * 3);
  if (format === "ascii") {
    const rows = decoder.decode(bytes.subarray(body)).split("\n");
    for (let i = 0; i < vertices; i++) {
      const values = rows[i].trim().split(/\s+/).map(Number);
      for (let k = 0; k < 3; k++) out[i * 3 + k] = values[index[k]];
    }
    return out;
  }
  const littleEndian = format === "binary_little_endian";
  if (!littleEndian && format !== "binary_big_endian") {
    throw new Error(`unknown PLY format ${format}`);
  }
  const layout = properties.map((p) => scalar(p.type));
  const offsets = [];
  let stride = 0;
  for (const [size] of layout) {
    offsets.push(stride);
    stride += size;
  }
  if (body + vertices * stride > bytes.length) throw new Error("the file is shorter than its header says");
  const view = new DataView(bytes.buffer, bytes.byteOffset + body);
  for (let i = 0; i < vertices; i++) {
    for (let k = 0; k < 3; k++) {
      const p = index[k];
      out[i * 3 + k] = layout[p][1](view, i * stride + offsets[p], littleEndian);
    }
  }
  return out;
}

/** LZF decompression (liblzf's format), the codec of PCD's binary_compressed. */
function lzf(input, size) {
  const out = new Uint8Array(size);
  let i = 0;
  let o = 0;
  while (i < input.length) {
    const ctrl = input[i++];
    if (ctrl < 32) {
      const n = ctrl + 1;
      if (o + n > size || i + n > input.length) throw new Error("corrupt LZF data");
      out.set(input.subarray(i, i + n), o);
      i += n;
      o += n;
    } else {
      let n = ctrl >> 5;
      if (n === 7) n += input[i++];
      n += 2;
      const ref = o - ((ctrl & 0x1f) << 8) - input[i++] - 1;
      if (ref < 0 || o + n > size) throw new Error("corrupt LZF data");
      for (let k = 0; k < n; k++) out[o++] = out[ref + k];
    }
  }
  return out;
}

const PCD_TYPES = {
  "F4": "float", "F8": "double",
  "I1": "char", "I2": "short", "I4": "int", "I8": "long",
  "U1": "uchar", "U2": "ushort", "U4": "uint", "U8": "ulong",
};

/** x, y, z of a PCD v0.7 file (DATA ascii, binary or binary_compressed). */
export function readPcd(bytes) {
  const { lines, body } = header(bytes, (l) => l.startsWith("DATA"));
  const fields = {};
  for (const line of lines) {
    if (line.startsWith("#") || !line) continue;
    const [key, ...values] = line.split(/\s+/);
    fields[key] = values;
  }
  const names = fields.FIELDS ?? [];
  const sizes = (fields.SIZE ?? []).map(Number);
  const types = fields.TYPE ?? [];
  const counts = (fields.COUNT ?? names.map(() => "1")).map(Number);
  const points = Number((fields.POINTS ?? [])[0] ?? Number(fields.WIDTH) * Number(fields.HEIGHT));
  const data = (fields.DATA ?? [])[0];
  const index = ["x", "y", "z"].map((n) => names.indexOf(n));
  if (index.includes(-1)) throw new Error("the PCD fields lack x, y or z");
  const out = new Float32Array(points * 3);
  if (data === "ascii") {
    // Each field takes COUNT columns.
    const column = [];
    let c = 0;
    for (const n of counts) {
      column.push(c);
      c += n;
    }
    const rows = decoder.decode(bytes.subarray(body)).split("\n");
    for (let i = 0; i < points; i++) {
      const values = rows[i].trim().split(/\s+/).map(Number);
      for (let k = 0; k < 3; k++) out[i * 3 + k] = values[column[index[k]]];
    }
    return out;
  }
  const readers = types.map((t, i) => scalar(PCD_TYPES[`${t}${sizes[i]}`] ?? "?"));
  if (data === "binary") {
    let stride = 0;
    const offsets = sizes.map((s, i) => {
      const o = stride;
      stride += s * counts[i];
      return o;
    });
    if (body + points * stride > bytes.length) throw new Error("the file is shorter than its header says");
    const view = new DataView(bytes.buffer, bytes.byteOffset + body);
    for (let i = 0; i < points; i++) {
      for (let k = 0; k < 3; k++) {
        out[i * 3 + k] = readers[index[k]][1](view, i * stride + offsets[index[k]], true);
      }
    }
    return out;
  }
  if (data === "binary_compressed") {
    const prefix = new DataView(bytes.buffer, bytes.byteOffset + body, 8);
    const compressed = prefix.getUint32(0, true);
    const size = prefix.getUint32(4, true);
    const raw = lzf(bytes.subarray(body + 8, body + 8 + compressed), size);
    // Field-major: all of field 0, then all of field 1, ...
    let start = 0;
    const starts = sizes.map((s, i) => {
      const o = start;
      start += s * counts[i] * points;
      return o;
    });
    const view = new DataView(raw.buffer);
    for (let i = 0; i < points; i++) {
      for (let k = 0; k < 3; k++) {
        const f = index[k];
        out[i * 3 + k] = readers[f][1](view, starts[f] + i * sizes[f] * counts[f], true);
      }
    }
    return out;
  }
  throw new Error(`unknown PCD DATA ${data}`);
}

/** Width and height from a PNG's IHDR chunk. */
export function pngSize(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset);
  if (bytes.length < 24 || view.getUint32(0) !== 0x89504e47) throw new Error("not a PNG file");
  return { width: view.getUint32(16), height: view.getUint32(20) };
}

async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

/** The samples of a 16-bit grayscale, non-interlaced PNG, row-major. */
export async function readPng16(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset);
  const { width, height } = pngSize(bytes);
  const depth = bytes[24];
  const colorType = bytes[25];
  const interlace = bytes[28];
  if (depth !== 16 || colorType !== 0) {
    throw new Error(`the page draws 16-bit grayscale PNGs; this one has ${depth}-bit colour type ${colorType}`);
  }
  if (interlace !== 0) throw new Error("the page does not draw interlaced PNGs");
  const idat = [];
  for (let o = 8; o + 8 <= bytes.length;) {
    const length = view.getUint32(o);
    const type = decoder.decode(bytes.subarray(o + 4, o + 8));
    if (type === "IDAT") idat.push(bytes.subarray(o + 8, o + 8 + length));
    if (type === "IEND") break;
    o += 12 + length;
  }
  const raw = await inflate(new Uint8Array(await new Blob(idat).arrayBuffer()));
  // Undo the per-row filters (PNG spec, section 9); 2 bytes per pixel.
  const bpp = 2;
  const stride = width * bpp;
  const pixels = new Uint8Array(height * stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const row = pixels.subarray(y * stride, (y + 1) * stride);
    const up = y > 0 ? pixels.subarray((y - 1) * stride, y * stride) : new Uint8Array(stride);
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? row[x - bpp] : 0;
      const b = up[x];
      const c = x >= bpp ? up[x - bpp] : 0;
      let predictor = 0;
      if (filter === 1) predictor = a;
      else if (filter === 2) predictor = b;
      else if (filter === 3) predictor = (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c;
        const pa = Math.abs(p - a);
        const pb = Math.abs(p - b);
        const pc = Math.abs(p - c);
        predictor = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      row[x] = (src[x] + predictor) & 0xff;
    }
  }
  const samples = new Uint16Array(width * height);
  for (let i = 0; i < samples.length; i++) samples[i] = (pixels[2 * i] << 8) | pixels[2 * i + 1];
  return { width, height, samples };
}

/**
 * Back-projects depth samples through a pinhole camera (pixel centres at integer coordinates):
 * x = (u - cx) z / fx, y = (v - cy) z / fy; samples of 0 carry no depth.
 */
export function backProject({ width, samples }, { fx, fy, cx, cy, depth_scale }) {
  const out = [];
  for (let i = 0; i < samples.length; i++) {
    if (samples[i] === 0) continue;
    const z = samples[i] * depth_scale;
    const u = i % width;
    const v = Math.floor(i / width);
    out.push(((u - cx) * z) / fx, ((v - cy) * z) / fy, z);
  }
  return new Float32Array(out);
}
