// The legend: one row per shape of primitives.json, its type and parameters, in the colour its
// region has in the mesh. Hovering or clicking a row highlights the region, and the other way.
import type { Color } from "three";

export interface Primitive {
  id: number;
  type: string;
  point_count: number;
  rms: number;
  [parameter: string]: unknown;
}

const NOT_PARAMETERS = new Set(["id", "type", "point_count", "rms"]);

function formatValue(value: unknown): string {
  if (typeof value === "number") return Number.isInteger(value) ? String(value) : value.toFixed(4);
  if (Array.isArray(value)) return `(${value.map(formatValue).join(", ")})`;
  return String(value);
}

/** "normal (0.0000, 1.0000, 0.0000), d 0.8000" */
export function formatParameters(p: Primitive): string {
  return Object.entries(p)
    .filter(([key]) => !NOT_PARAMETERS.has(key))
    .map(([key, value]) => `${key} ${formatValue(value)}`)
    .join(", ");
}

export class Legend {
  private rows = new Map<number, HTMLLIElement>();
  private pinned: number | null = null;
  /** Called with the shape to highlight (null = none). */
  onHighlight: (primitive: number | null) => void = () => {};

  constructor(private readonly list: HTMLOListElement) {}

  show(primitives: Primitive[], colors: Map<number, Color>, triangles: Map<number, number>): void {
    this.list.replaceChildren();
    this.rows.clear();
    this.pinned = null;
    for (const p of primitives) {
      const row = document.createElement("li");
      row.dataset.primitive = String(p.id);
      row.dataset.type = p.type;
      const swatch = document.createElement("span");
      swatch.className = "swatch";
      const color = colors.get(p.id);
      swatch.style.background = color ? `#${color.getHexString()}` : "transparent";
      const title = document.createElement("b");
      title.textContent = `#${p.id} ${p.type}`;
      const facts = document.createElement("span");
      facts.className = "facts";
      const meshed = triangles.has(p.id) ? `${triangles.get(p.id)} triangles` : "not meshed";
      facts.textContent = `${p.point_count} points, rms ${p.rms.toExponential(2)}, ${meshed}`;
      const params = document.createElement("span");
      params.className = "params";
      params.textContent = formatParameters(p);
      row.append(swatch, title, facts, params);
      row.addEventListener("mouseenter", () => this.onHighlight(p.id));
      row.addEventListener("mouseleave", () => this.onHighlight(this.pinned));
      row.addEventListener("click", () => this.pin(this.pinned === p.id ? null : p.id));
      this.list.append(row);
      this.rows.set(p.id, row);
    }
  }

  /** Marks a row as highlighted (from a hover over the mesh), or the pinned one with null. */
  mark(primitive: number | null): void {
    const shown = primitive ?? this.pinned;
    for (const [id, row] of this.rows) row.classList.toggle("active", id === shown);
    if (shown !== null) this.rows.get(shown)?.scrollIntoView({ block: "nearest" });
  }

  /** Keeps a shape highlighted until another click (a click on the mesh, or on its row). */
  pin(primitive: number | null): void {
    this.pinned = primitive;
    this.mark(primitive);
    this.onHighlight(primitive);
  }

  get pinnedShape(): number | null {
    return this.pinned;
  }

  clear(): void {
    this.list.replaceChildren();
    this.rows.clear();
    this.pinned = null;
  }
}
