// Forwards every method of a service to a backend transport, message for message. The gateway
// only translates protocols (gRPC-Web / Connect / gRPC in, gRPC out): no method is special-cased,
// so a method added to the proto is forwarded without touching this file.
import { Code, ConnectError } from "@connectrpc/connect";

// Headers that describe one hop's protocol and must not be copied to the next hop.
const HOP_HEADERS = new Set([
  "accept-encoding", "connection", "content-encoding", "content-length", "content-type", "date",
  "keep-alive", "server", "te", "trailer", "transfer-encoding", "upgrade", "vary",
]);
const HOP_PREFIXES = ["grpc-", "connect-", ":"];

function isHopHeader(name) {
  return HOP_HEADERS.has(name) || HOP_PREFIXES.some((p) => name.startsWith(p));
}

// The backend's custom metadata onto this hop's headers (or trailers).
function copyMetadata(from, to) {
  from?.forEach((value, name) => {
    if (!isHopHeader(name)) to.append(name, value);
  });
}

// The request headers the backend needs (the bearer token), nothing else.
function forwardedHeaders(ctx, names) {
  const headers = new Headers();
  for (const name of names) {
    const value = ctx.requestHeader.get(name);
    if (value !== null) headers.set(name, value);
  }
  return headers;
}

// The backend's error with its code, message and details (e.g. UploadOffsetMismatch) kept, but
// without the backend's protocol headers, which would clash with this hop's.
function translateError(error) {
  const e = ConnectError.from(error);
  const metadata = new Headers();
  copyMetadata(e.metadata, metadata);
  return new ConnectError(e.rawMessage, e.code, metadata, e.details, e.cause);
}

async function* single(message) {
  yield message;
}

/**
 * An implementation of `service` for ConnectRouter.service() in which every method calls the same
 * method over `transport`. `headers` lists the request headers passed through; `log(method, code,
 * ms)` is called once per call when it ends.
 */
export function forwardingService(service, transport, { headers = ["authorization"], log } = {}) {
  const impl = {};
  for (const method of service.methods) {
    impl[method.localName] = handlerFor(method, transport, headers, log ?? (() => {}));
  }
  return impl;
}

function handlerFor(method, transport, headerNames, log) {
  // Runs `body`, logs its outcome, and turns a backend error into this hop's error.
  const track = async (body) => {
    const start = performance.now();
    let code = "OK";
    try {
      return await body();
    } catch (error) {
      const e = translateError(error);
      code = Code[e.code];
      throw e;
    } finally {
      log(method.name, code, performance.now() - start);
    }
  };
  const call = (ctx, input) =>
    transport.stream(method, ctx.signal, ctx.timeoutMs(), forwardedHeaders(ctx, headerNames), input);

  switch (method.methodKind) {
    case "unary":
      return (request, ctx) =>
        track(async () => {
          const response = await transport.unary(method, ctx.signal, ctx.timeoutMs(),
                                                 forwardedHeaders(ctx, headerNames), request);
          copyMetadata(response.header, ctx.responseHeader);
          copyMetadata(response.trailer, ctx.responseTrailer);
          return response.message;
        });
    case "client_streaming":
      return (requests, ctx) =>
        track(async () => {
          const response = await call(ctx, requests);
          copyMetadata(response.header, ctx.responseHeader);
          let last;
          for await (const message of response.message) last = message;
          copyMetadata(response.trailer, ctx.responseTrailer);
          return last;
        });
    case "server_streaming":
    case "bidi_streaming": {
      const streaming = method.methodKind === "server_streaming";
      return async function* (input, ctx) {
        const start = performance.now();
        let code = "OK";
        try {
          const response = await call(ctx, streaming ? single(input) : input);
          copyMetadata(response.header, ctx.responseHeader);
          // Each backend message goes out as it arrives: WatchJob snapshots and ReadArtifact
          // chunks are never buffered whole.
          for await (const message of response.message) yield message;
          copyMetadata(response.trailer, ctx.responseTrailer);
        } catch (error) {
          const e = translateError(error);
          code = Code[e.code];
          throw e;
        } finally {
          log(method.name, code, performance.now() - start);
        }
      };
    }
    default:
      throw new Error(`${method.name}: unknown method kind ${method.methodKind}`);
  }
}
