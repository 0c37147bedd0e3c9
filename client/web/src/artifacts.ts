// ReadArtifact: an artifact's bytes, chunk by chunk, each checked against its CRC-32C and the
// whole against its size (the stream carries both).
import type { ReconstructionClient } from "./client.js";
import { crc32c } from "./checksums.js";
import { ArtifactKind } from "./gen/primesh/v1/resources_pb.js";

export async function readArtifact(
  client: ReconstructionClient,
  job: string,
  kind: ArtifactKind,
  onProgress?: (received: number, total: number) => void,
): Promise<Uint8Array> {
  const parts: Uint8Array[] = [];
  let received = 0;
  let total = -1;
  for await (const chunk of client.readArtifact({ job, kind })) {
    if (Number(chunk.offset) !== received) throw new Error(`${ArtifactKind[kind]}: chunk at ${chunk.offset}, expected ${received}`);
    if (crc32c(chunk.data) !== chunk.crc32c) throw new Error(`${ArtifactKind[kind]}: CRC-32C mismatch at ${received}`);
    parts.push(chunk.data);
    received += chunk.data.length;
    total = Number(chunk.sizeBytes);
    onProgress?.(received, total);
  }
  if (total >= 0 && received !== total) throw new Error(`${ArtifactKind[kind]}: ${received} of ${total} bytes`);
  const out = new Uint8Array(received);
  let at = 0;
  for (const part of parts) {
    out.set(part, at);
    at += part.length;
  }
  return out;
}
