// The browser's upload path: StartUpload, then WriteUploadChunk per chunk (a browser cannot stream
// a request body over gRPC-Web, so the client-streaming WriteUpload is not used), resuming from
// the server's committed size. The same file gives the same upload (request_id from its sha256),
// so dropping it again after a broken connection continues where it stopped.
import { Code, ConnectError } from "@connectrpc/connect";
import type { ReconstructionClient } from "./client.js";
import { crc32c, sha256Hex } from "./checksums.js";
import { type Upload, Upload_State } from "./gen/primesh/v1/resources_pb.js";
import { UploadOffsetMismatchSchema } from "./gen/primesh/v1/resources_pb.js";

export type UploadProgress = (sentBytes: number, totalBytes: number, phase: string) => void;

export async function uploadFile(
  client: ReconstructionClient,
  file: File,
  onProgress: UploadProgress,
  signal: AbortSignal,
): Promise<Upload> {
  onProgress(0, file.size, "checksum");
  const bytes = new Uint8Array(await file.arrayBuffer());
  const sha256 = await sha256Hex(bytes);
  let upload = await client.startUpload(
    { sizeBytes: BigInt(bytes.length), sha256, fileName: file.name, requestId: `viewer-${sha256}` },
    { signal },
  );
  const chunkSize = upload.chunkSize > 0 ? upload.chunkSize : 1 << 20;
  let offset = Number(upload.committedSize);
  while (upload.state !== Upload_State.COMPLETE) {
    onProgress(offset, bytes.length, "upload");
    const data = bytes.subarray(offset, Math.min(offset + chunkSize, bytes.length));
    try {
      upload = await client.writeUploadChunk(
        { name: upload.name, writeOffset: BigInt(offset), data, crc32c: crc32c(data) },
        { signal },
      );
    } catch (error) {
      // Another tab (or an earlier try) moved the upload on: continue from where the server is.
      const mismatch = error instanceof ConnectError && error.code === Code.FailedPrecondition
        ? error.findDetails(UploadOffsetMismatchSchema)[0] : undefined;
      if (!mismatch) throw error;
      offset = Number(mismatch.committedSize);
      continue;
    }
    offset = Number(upload.committedSize);
  }
  onProgress(bytes.length, bytes.length, "upload");
  return upload;
}
