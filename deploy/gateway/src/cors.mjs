// CORS for browsers that load the viewer from another origin than the gateway. Off unless origins
// are configured: the viewer the gateway serves itself is same-origin and needs none.
import { cors as connectCors } from "@connectrpc/connect";

const allowedHeaders = [...connectCors.allowedHeaders, "Authorization"].join(", ");
const exposedHeaders = [...connectCors.exposedHeaders].join(", ");
const allowedMethods = [...connectCors.allowedMethods].join(", ");

/**
 * A function (req, res) -> handled that sets the CORS headers for an allowed Origin and answers a
 * preflight (then returns true). `origins` is a list of origins or ["*"]; empty disables CORS.
 */
export function corsHandler(origins) {
  const any = origins.includes("*");
  return (req, res) => {
    const origin = req.headers.origin;
    if (origins.length === 0 || !origin || !(any || origins.includes(origin))) return false;
    res.setHeader("Access-Control-Allow-Origin", any ? "*" : origin);
    if (!any) res.setHeader("Vary", "Origin");
    res.setHeader("Access-Control-Expose-Headers", exposedHeaders);
    if (req.method === "OPTIONS" && req.headers["access-control-request-method"]) {
      res.setHeader("Access-Control-Allow-Methods", allowedMethods);
      res.setHeader("Access-Control-Allow-Headers", allowedHeaders);
      res.setHeader("Access-Control-Max-Age", "7200");
      res.writeHead(204).end();
      return true;
    }
    return false;
  };
}
