// The service client: gRPC-Web to the page's own origin (the gateway, or Envoy's gRPC-Web filter in
// front of primesh-server), with the bearer token the user entered once.
import { createClient, type Client, type Interceptor } from "@connectrpc/connect";
import { createGrpcWebTransport } from "@connectrpc/connect-web";
import { Reconstruction } from "./gen/primesh/v1/reconstruction_service_pb.js";

export type ReconstructionClient = Client<typeof Reconstruction>;

const TOKEN_KEY = "primesh.token";

export function savedToken(): string {
  return localStorage.getItem(TOKEN_KEY) ?? "";
}

export function saveToken(token: string): void {
  if (token) localStorage.setItem(TOKEN_KEY, token);
  else localStorage.removeItem(TOKEN_KEY);
}

// Read on every call, so a token saved after the page loaded applies to the next call.
const bearer: Interceptor = (next) => (request) => {
  const token = savedToken();
  if (token) request.header.set("authorization", `Bearer ${token}`);
  return next(request);
};

/** The client of the service at `baseUrl` (default: where the page came from, without its file). */
export function serviceClient(baseUrl = new URL(".", location.href).href.replace(/\/$/, "")) {
  return createClient(
    Reconstruction,
    createGrpcWebTransport({ baseUrl, useBinaryFormat: true, interceptors: [bearer] }),
  );
}
