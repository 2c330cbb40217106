#!/usr/bin/env bash
# Checks a built image of the service without a container runtime (`podman run` is refused by
# this sandbox: setrlimit): the image's filesystem is mounted read-only (`podman image mount`),
# and its server runs under `chroot` as the image's user, with the image's environment and
# working directory, a fresh host folder bind-mounted on its data volume /srv/data, and /proc,
# /dev and a tmpfs /tmp bound in a private mount namespace (gone when the server stops). Checks:
#   1. GET /health answers 200;
#   2. GET / serves the dashboard's HTML;
#   3. POST /v1/studies stores a study: 201, and the SQLite file under /srv/data holds its row.
# Then the server is stopped and the image unmounted. Exit status non-zero when a check fails.
#
# Usage: ops/image/check.sh [IMAGE]   (default localhost/lateral-dynamics:latest; as root)
# Env:   CHECK_PORT (8765), CHECK_TIMEOUT seconds for the server to answer (60), KEEP_DATA=1.
set -euo pipefail

IMAGE=${1:-${IMAGE:-localhost/lateral-dynamics:latest}}
PORT=${CHECK_PORT:-8765}
TIMEOUT=${CHECK_TIMEOUT:-60}
BASE="http://127.0.0.1:${PORT}"
START=$(date +%s%N)
elapsed() { local ns=$(( $(date +%s%N) - START )); printf '%d.%d' $((ns / 1000000000)) $((ns / 100000000 % 10)); }

step() { printf '== %s\n' "$*"; }
fail() { printf 'FAIL: %s\n' "$*" >&2; FAILED=1; }
FAILED=0

command -v podman >/dev/null || { echo "podman is not installed (ops/image/build.sh installs it)" >&2; exit 2; }
command -v curl >/dev/null || { echo "curl is not installed" >&2; exit 2; }

# The image's configuration: user, working directory, environment, volume.
inspect() { podman image inspect --format "$1" "$IMAGE"; }
USER_NAME=$(inspect '{{.Config.User}}')
WORKDIR=$(inspect '{{.Config.WorkingDir}}')
mapfile -t IMAGE_ENV < <(inspect '{{range .Config.Env}}{{println .}}{{end}}' | sed '/^$/d')
VOLUMES=$(inspect '{{range $k, $v := .Config.Volumes}}{{$k}} {{end}}')
case " $VOLUMES " in *" /srv/data "*) ;; *) fail "image declares no volume /srv/data ($VOLUMES)";; esac

# Another server on the port would answer the checks in this image's place.
if curl -s -o /dev/null -m 2 "$BASE/"; then
    echo "FAIL: something already answers on $BASE (set CHECK_PORT)" >&2; exit 1
fi

MNT=$(podman image mount "$IMAGE")
DATA=$(mktemp -d /tmp/lateral-dynamics-data.XXXXXX)
LOG=$(mktemp /tmp/lateral-dynamics-server.XXXXXX.log)
SERVER_PID=
cleanup() {
    if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
        kill -TERM "$SERVER_PID" 2>/dev/null || true
        for _ in $(seq 50); do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.2; done
        kill -KILL "$SERVER_PID" 2>/dev/null || true
        wait "$SERVER_PID" 2>/dev/null || true
    fi
    podman image unmount "$IMAGE" >/dev/null || echo "warning: could not unmount $IMAGE" >&2
    [ "${KEEP_DATA:-}" = 1 ] && echo "data kept in $DATA, server log $LOG" || rm -rf "$DATA" "$LOG"
}
trap cleanup EXIT

# uid:gid of the image's user, from the image's own /etc/passwd.
if [[ "$USER_NAME" =~ ^[0-9]+(:[0-9]+)?$ ]]; then
    USERSPEC=$USER_NAME; [[ "$USERSPEC" == *:* ]] || USERSPEC="$USERSPEC:$USERSPEC"
else
    USERSPEC=$(awk -F: -v u="${USER_NAME:-root}" '$1 == u {print $3 ":" $4}' "$MNT/etc/passwd")
    [ -n "$USERSPEC" ] || { fail "user '$USER_NAME' not in the image's /etc/passwd"; exit 1; }
fi
chown "$USERSPEC" "$DATA"
HOME_DIR=$(awk -F: -v u="${USER_NAME}" '$1 == u {print $6}' "$MNT/etc/passwd")
step "image $IMAGE mounted at $MNT; serving as $USER_NAME ($USERSPEC) from ${WORKDIR:-/} on $BASE"

# The image's CMD, with its host and port changed to loopback and $PORT.
mapfile -t CMD < <(inspect '{{range .Config.Cmd}}{{println .}}{{end}}' | sed '/^$/d')
for i in "${!CMD[@]}"; do
    case "${CMD[$i]}" in
        --host) CMD[i+1]=127.0.0.1 ;;
        --port) CMD[i+1]=$PORT ;;
    esac
done

unshare --mount --propagation private -- /bin/sh -c '
    set -e
    mnt=$1 data=$2 userspec=$3 workdir=$4; shift 4
    mount --rbind /proc "$mnt/proc"
    mount --rbind /dev "$mnt/dev"
    mount -t tmpfs -o mode=1777 tmpfs "$mnt/tmp"
    mount --bind "$data" "$mnt/srv/data"
    exec chroot --userspec="$userspec" "$mnt" /usr/bin/env -i "$@"
' sh "$MNT" "$DATA" "$USERSPEC" "${WORKDIR:-/}" \
    "${IMAGE_ENV[@]}" HOME="${HOME_DIR:-/}" \
    /bin/sh -c 'cd "$0" && exec "$@"' "${WORKDIR:-/}" "${CMD[@]}" >"$LOG" 2>&1 &
SERVER_PID=$!

step "waiting for $BASE/health (at most ${TIMEOUT} s)"
UP=0
for _ in $(seq $((TIMEOUT * 5))); do
    if curl -fsS -o /dev/null "$BASE/health" 2>/dev/null; then UP=1; break; fi
    kill -0 "$SERVER_PID" 2>/dev/null || break
    sleep 0.2
done
if [ "$UP" != 1 ]; then
    fail "the server did not answer /health; its log:"; cat "$LOG" >&2; exit 1
fi
echo "   answering $(elapsed) s after the check started"
SERVER_UID=$(stat -c %u "/proc/$SERVER_PID")
echo "   server pid $SERVER_PID runs as uid $SERVER_UID: $(tr '\0' ' ' < "/proc/$SERVER_PID/cmdline")"
[ "$SERVER_UID" = "${USERSPEC%%:*}" ] || fail "the server runs as uid $SERVER_UID, not ${USERSPEC%%:*}"

step "1. GET /health"
HEALTH=$(curl -sS -w '\n%{http_code}' "$BASE/health")
echo "   ${HEALTH//$'\n'/ -> }"
[ "${HEALTH##*$'\n'}" = 200 ] || fail "/health did not answer 200"

step "2. GET / (the dashboard)"
PAGE=$(curl -sS -w '\n%{http_code} %{content_type}' "$BASE/")
STATUS=${PAGE##*$'\n'}
echo "   $STATUS, $(printf '%s' "$PAGE" | wc -c) bytes"
[[ "$STATUS" == "200 text/html"* ]] || fail "GET / is not a 200 text/html page"
grep -qi '<html' <<<"$PAGE" || fail "GET / has no <html"
for asset in $(grep -o 'src="[^"]*\.js"' <<<"$PAGE" | sed 's/src="//; s/"$//' | head -5); do
    case "$asset" in http*) continue ;; /*) url="$BASE$asset" ;; *) url="$BASE/$asset" ;; esac
    code=$(curl -sS -o /dev/null -w '%{http_code}' "$url")
    echo "   $asset -> $code"
    [ "$code" = 200 ] || fail "dashboard asset $asset answered $code"
done

step "3. POST /v1/studies (stored under /srv/data)"
BODY='{"name": "image check", "model": {"aircraft": {"preset": "navion"}},
 "measurement": {"kind": "frequency_response", "omega_rad_s": [1.0, 4.0, 5.0],
  "channels": {"r": {"magnitude_db": [1.7, 7.7, 11.4], "phase_deg": [-53.5, -84.2, -159.9],
                     "coherence": [0.95, 0.97, 0.98]}}, "averages": 20}}'
CREATED=$(curl -sS -w '\n%{http_code}' -H 'content-type: application/json' -d "$BODY" "$BASE/v1/studies")
STATUS=${CREATED##*$'\n'}
ID=$(sed -n 's/.*"id" *: *"\([^"]*\)".*/\1/p' <<<"${CREATED%$'\n'*}" | head -1)
echo "   $STATUS, id ${ID:-?}"
[ "$STATUS" = 201 ] || fail "POST /v1/studies answered $STATUS: ${CREATED%$'\n'*}"
if [ -n "$ID" ]; then
    code=$(curl -sS -o /dev/null -w '%{http_code}' "$BASE/v1/studies/$ID")
    echo "   GET /v1/studies/$ID -> $code"
    [ "$code" = 200 ] || fail "the stored study does not read back"
fi
DB="$DATA/studies.db"
if [ -s "$DB" ]; then
    echo "   /srv/data: $(ls -ln "$DATA" | awk 'NR > 1 {print $NF " (" $5 " bytes, uid " $3 ")"}' | paste -sd ' ')"
    if command -v sqlite3 >/dev/null; then
        ROWS=$(sqlite3 "file:$DB?mode=ro" 'SELECT count(*) FROM studies' 2>&1 || true)
        echo "   studies in the SQLite file: $ROWS"
        [ "$ROWS" = 1 ] || fail "expected 1 study in $DB, found '$ROWS'"
    fi
else
    fail "no SQLite file at /srv/data/studies.db"
fi

echo "== check took $(elapsed) s: $([ "$FAILED" = 0 ] && echo 'all checks passed' || echo 'FAILED')"
exit "$FAILED"
