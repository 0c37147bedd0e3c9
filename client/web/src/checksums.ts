// The two checksums of the upload protocol: CRC-32C per chunk, SHA-256 of the whole file.
import { sha256 } from "@noble/hashes/sha2.js";

const CRC32C_TABLE = (() => {
  const table = new Uint32Array(256);
  for (let b = 0; b < 256; b++) {
    let c = b;
    for (let k = 0; k < 8; k++) c = c & 1 ? (c >>> 1) ^ 0x82f63b78 : c >>> 1;
    table[b] = c >>> 0;
  }
  return table;
})();

/** CRC-32C (Castagnoli) of `data`, as the server computes it. */
export function crc32c(data: Uint8Array): number {
  let crc = 0xffffffff;
  for (let i = 0; i < data.length; i++) crc = CRC32C_TABLE[(crc ^ data[i]) & 0xff] ^ (crc >>> 8);
  return (crc ^ 0xffffffff) >>> 0;
}

function hex(bytes: Uint8Array): string {
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

/**
 * SHA-256 of `data` in lowercase hex. WebCrypto exists only in a secure context (https or
 * localhost); a page served over plain http from another host falls back to @noble/hashes.
 */
export async function sha256Hex(data: Uint8Array): Promise<string> {
  if (globalThis.crypto?.subtle) {
    return hex(new Uint8Array(await crypto.subtle.digest("SHA-256", data as BufferSource)));
  }
  return hex(sha256(data));
}
