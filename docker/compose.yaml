# docker compose -f docker/compose.yaml up --build    (or podman-compose, see docs/server.md "Container")
# Then: MILLKIN_TOKEN=... millkin --server http://127.0.0.1:8080 submit pbm examples/pbm-nonlinear.json --wait
services:
  millkin:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    environment:
      MILLKIN_PORT: "8080"
      MILLKIN_TOKEN: "${MILLKIN_TOKEN:?set MILLKIN_TOKEN to the bearer token POST and DELETE will need}"
      MILLKIN_WORKERS: "0"
    ports:
      - "127.0.0.1:8080:8080"   # published on loopback only; widen deliberately
    volumes:
      - millkin-data:/data
    healthcheck:
      # exec form, with the image's own client (the runtime image has no curl)
      test: ["CMD", "millkin", "--server", "http://127.0.0.1:8080", "health"]
      interval: 10s
      timeout: 3s
      retries: 3
volumes:
  millkin-data:
