// Errors in words: the service's canonical code, what it means for the user, and its message.
import { Code, ConnectError } from "@connectrpc/connect";

const HINTS: Partial<Record<Code, string>> = {
  [Code.Unauthenticated]: "the service needs a valid bearer token: enter it at the top",
  [Code.PermissionDenied]: "this token may not do that",
  [Code.Unavailable]: "the service cannot be reached",
  [Code.ResourceExhausted]: "the service is full (queue or size limit)",
  [Code.InvalidArgument]: "the request was refused",
  [Code.NotFound]: "not found",
  [Code.DataLoss]: "the data arrived damaged",
  [Code.DeadlineExceeded]: "it took too long",
  [Code.FailedPrecondition]: "not possible in this state",
  [Code.Canceled]: "cancelled",
};

/** A sentence for any error thrown by a call (or by the viewer itself). */
export function describeError(error: unknown, doing: string): string {
  if (error instanceof ConnectError) {
    const hint = HINTS[error.code];
    return `${doing}: ${Code[error.code]}${hint ? ` (${hint})` : ""}: ${error.rawMessage}`;
  }
  return `${doing}: ${error instanceof Error ? error.message : String(error)}`;
}
