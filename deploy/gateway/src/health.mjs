// /healthz: 200 when the backend's gRPC health service says SERVING, else 503, so a load
// balancer stops sending traffic to a gateway whose backend is gone.
import { createClient } from "@connectrpc/connect";
import { Health, HealthCheckResponse_ServingStatus } from "../gen/grpc/health/v1/health_pb.js";

export function healthz(transport) {
  const client = createClient(Health, transport);
  return async (_req, res) => {
    let status = "UNKNOWN";
    let error;
    try {
      const answer = await client.check({}, { timeoutMs: 2000 });
      status = HealthCheckResponse_ServingStatus[answer.status];
    } catch (e) {
      error = String(e.message ?? e);
    }
    const ok = status === "SERVING";
    res.writeHead(ok ? 200 : 503, { "Content-Type": "application/json", "Cache-Control": "no-store" });
    res.end(JSON.stringify({ status, backend: ok ? "up" : "down", ...(error && { error }) }) + "\n");
  };
}
