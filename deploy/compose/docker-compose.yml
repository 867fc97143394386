# The service behind nginx, with the gateway's own limits (body size, request rate, connection
# count, timeouts). Start with: docker compose -f deploy/compose/docker-compose.yml up --build
services:
  bridge-dynamics:
    build:
      context: ../..
      dockerfile: Dockerfile
    image: bridge-dynamics:0.1.0
    environment:
      BRIDGE_DYNAMICS_ADDR: 0.0.0.0:8080
      BRIDGE_DYNAMICS_WORKERS: "2"
      BRIDGE_DYNAMICS_QUEUE: "4"
      BRIDGE_DYNAMICS_DEADLINE_SECS: "30"
      BRIDGE_DYNAMICS_LOG_FORMAT: json
    read_only: true
    user: "65532:65532"
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    expose: ["8080"]
    deploy:
      replicas: 2
      resources:
        limits:
          cpus: "2"
          memory: 1g
    restart: unless-stopped
    stop_grace_period: 40s

  gateway:
    image: nginx:1.27-alpine
    depends_on: [bridge-dynamics]
    ports: ["8080:8080"]
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    read_only: true
    tmpfs: [/var/cache/nginx, /var/run, /tmp]
    restart: unless-stopped
