# Envoy in front of primesh-server: the usual production alternative to deploy/gateway. Its
# gRPC-Web filter turns the viewer's gRPC-Web calls into gRPC (HTTP/2) to the backend; plain gRPC
# passes through. It does not speak the Connect protocol (curl with JSON) and serves no files, so
# the viewer's client/web/dist is served by a static file server behind the same origin (here
# `viewer_files`, e.g. nginx or `python3 -m http.server` on 127.0.0.1:8081).
#   envoy -c deploy/envoy/envoy.yaml
# Not run by the tests (Envoy is not packaged for Debian bookworm); checked with
# `envoy --mode validate -c deploy/envoy/envoy.yaml` where Envoy is installed.
static_resources:
  listeners:
    - name: web
      address:
        socket_address: { address: 0.0.0.0, port_value: 8080 }
      filter_chains:
        - filters:
            - name: envoy.filters.network.http_connection_manager
              typed_config:
                "@type": type.googleapis.com/envoy.extensions.filters.network.http_connection_manager.v3.HttpConnectionManager
                stat_prefix: primesh_web
                codec_type: AUTO  # HTTP/1.1 for gRPC-Web, HTTP/2 (h2c) for gRPC
                route_config:
                  name: primesh
                  virtual_hosts:
                    - name: primesh
                      domains: ["*"]
                      # CORS only matters when the viewer is served from another origin.
                      typed_per_filter_config:
                        envoy.filters.http.cors:
                          "@type": type.googleapis.com/envoy.extensions.filters.http.cors.v3.CorsPolicy
                          allow_origin_string_match: [{ exact: "https://viewer.example.com" }]
                          allow_methods: "GET, POST, OPTIONS"
                          allow_headers: "authorization, content-type, x-grpc-web, x-user-agent, grpc-timeout, connect-protocol-version, connect-timeout-ms"
                          expose_headers: "grpc-status, grpc-message, grpc-status-details-bin"
                          max_age: "7200"
                      routes:
                        # Every method of the service; server streams (WatchJob, ReadArtifact)
                        # stay open as long as the job, so no route timeout.
                        - match: { prefix: "/primesh.v1.Reconstruction/" }
                          route:
                            cluster: primesh_server
                            timeout: 0s
                            max_stream_duration: { grpc_timeout_header_max: 0s }
                        - match: { prefix: "/grpc.health.v1.Health/" }
                          route: { cluster: primesh_server }
                        - match: { prefix: "/" }
                          route: { cluster: viewer_files }
                http_filters:
                  - name: envoy.filters.http.grpc_web
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.filters.http.grpc_web.v3.GrpcWeb
                  - name: envoy.filters.http.cors
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.filters.http.cors.v3.Cors
                  - name: envoy.filters.http.router
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.filters.http.router.v3.Router
                # The bearer token (authorization) passes through unchanged, as all headers do.
                stream_idle_timeout: 0s
  clusters:
    - name: primesh_server
      type: STRICT_DNS
      connect_timeout: 2s
      # primesh-server speaks gRPC: HTTP/2 to the upstream.
      typed_extension_protocol_options:
        envoy.extensions.upstreams.http.v3.HttpProtocolOptions:
          "@type": type.googleapis.com/envoy.extensions.upstreams.http.v3.HttpProtocolOptions
          explicit_http_config:
            http2_protocol_options: {}
      health_checks:
        - timeout: 1s
          interval: 10s
          unhealthy_threshold: 2
          healthy_threshold: 1
          grpc_health_check: {}
      load_assignment:
        cluster_name: primesh_server
        endpoints:
          - lb_endpoints:
              - endpoint:
                  address:
                    socket_address: { address: 127.0.0.1, port_value: 50051 }
    - name: viewer_files
      type: STRICT_DNS
      connect_timeout: 2s
      load_assignment:
        cluster_name: viewer_files
        endpoints:
          - lb_endpoints:
              - endpoint:
                  address:
                    socket_address: { address: 127.0.0.1, port_value: 8081 }
