# landoptd with a named volume for its job store and a tokens file as a secret.
#   cp docker/tokens.example docker/tokens.txt   # then put real random tokens in it
#   docker compose -f docker/compose.yaml up -d --build
# The dashboard is then at http://HOST:8080/ (enter your token in its header).
name: landopt

services:
  landoptd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    volumes:
      - landopt-data:/var/lib/landopt
    secrets:
      - landopt_tokens
    environment:
      LANDOPT_WORKERS: "2" # solves at once; one per core
      LANDOPT_LOG_LEVEL: info
    ports:
      # every interface of the host: the lab's network reaches the daemon (tokens required);
      # use "127.0.0.1:8080:8080" behind a reverse proxy on the same host
      - '0.0.0.0:8080:8080'
    restart: unless-stopped
    stop_grace_period: 90s # running solves may finish (landoptd --shutdown-grace-s)

volumes:
  landopt-data:

secrets:
  landopt_tokens:
    file: ./tokens.txt
