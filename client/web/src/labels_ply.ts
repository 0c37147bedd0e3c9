// labels.ply (binary little-endian, one vertex per input point with `float x y z …` and
// `int primitive`): positions and shape labels for the optional point cloud under the mesh.
const SIZES: Record<string, number> = {
  char: 1, uchar: 1, int8: 1, uint8: 1, short: 2, ushort: 2, int16: 2, uint16: 2,
  int: 4, uint: 4, int32: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8,
};

export interface LabelledPoints {
  positions: Float32Array; // x, y, z per point
  labels: Int32Array; // the shape's id, -1 for none
}

export function parseLabelsPly(bytes: Uint8Array): LabelledPoints {
  const headerEnd = findHeaderEnd(bytes);
  const header = new TextDecoder().decode(bytes.subarray(0, headerEnd)).split("\n");
  if (!header.some((l) => l.startsWith("format binary_little_endian"))) {
    throw new Error("labels.ply: not binary little-endian PLY");
  }
  let count = 0;
  let inVertex = false;
  let stride = 0;
  const offsets: Record<string, { at: number; type: string }> = {};
  for (const line of header) {
    const words = line.trim().split(/\s+/);
    if (words[0] === "element") {
      inVertex = words[1] === "vertex";
      if (inVertex) count = Number(words[2]);
    } else if (words[0] === "property" && inVertex) {
      offsets[words[2]] = { at: stride, type: words[1] };
      stride += SIZES[words[1]] ?? 0;
    }
  }
  for (const name of ["x", "y", "z"]) {
    if (offsets[name]?.type !== "float") throw new Error(`labels.ply: no float ${name}`);
  }
  const view = new DataView(bytes.buffer, bytes.byteOffset + headerEnd, count * stride);
  const positions = new Float32Array(count * 3);
  const labels = new Int32Array(count).fill(-1);
  const label = offsets["primitive"];
  for (let i = 0; i < count; i++) {
    const base = i * stride;
    positions[3 * i] = view.getFloat32(base + offsets.x.at, true);
    positions[3 * i + 1] = view.getFloat32(base + offsets.y.at, true);
    positions[3 * i + 2] = view.getFloat32(base + offsets.z.at, true);
    if (label) labels[i] = view.getInt32(base + label.at, true);
  }
  return { positions, labels };
}

function findHeaderEnd(bytes: Uint8Array): number {
  const marker = new TextEncoder().encode("end_header\n");
  const limit = Math.min(bytes.length, 1 << 16);
  outer: for (let i = 0; i + marker.length <= limit; i++) {
    for (let k = 0; k < marker.length; k++) if (bytes[i + k] !== marker[k]) continue outer;
    return i + marker.length;
  }
  throw new Error("labels.ply: no end_header");
}
