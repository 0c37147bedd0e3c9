# primesh-server with its data in a named volume, published on the host's loopback
# (PRIMESH_HOST_PORT, PRIMESH_HOST_METRICS_PORT; default 50051 and 9464).
#   podman-compose -f deploy/compose.yaml up -d      (or docker compose)
#   primesh submit scan.pcd --wait -o out --server 127.0.0.1:50051
services:
  primesh:
    image: localhost/primesh:dev
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    environment:
      PRIMESH_PORT: "50051"
      PRIMESH_METRICS_PORT: "9464"
      PRIMESH_WORKERS: "1"
    ports:
      - "127.0.0.1:${PRIMESH_HOST_PORT:-50051}:50051"
      - "127.0.0.1:${PRIMESH_HOST_METRICS_PORT:-9464}:9464"
    volumes:
      - primesh-data:/var/lib/primesh
    stop_signal: SIGTERM
    stop_grace_period: 30s
    restart: unless-stopped
volumes:
  primesh-data: {}
