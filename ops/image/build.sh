#!/usr/bin/env bash
# Builds the service's container image offline, as an air-gapped site would: no container
# registry is reached, and the image build itself runs without any network.
#   1. tools:      podman, mmdebstrap, curl from Debian's packages (only those missing; as root);
#   2. base:       `mmdebstrap` of Debian bookworm with python3.11, python3-venv and
#                  ca-certificates, imported with `podman import` as $BASE_IMAGE
#                  (localhost/bookworm-python:3.11); skipped when that image exists;
#   3. wheelhouse: the project's wheel (built from this tree) and its runtime dependencies
#                  (`pip download` of binary wheels for CPython 3.11 on the image's platform)
#                  in ops/image/wheelhouse/; the download is skipped while pyproject.toml is
#                  unchanged since the last one;
#   4. image:      `podman build --isolation chroot` of the Dockerfile in a network namespace of
#                  its own (no network at all) with --build-arg BASE_IMAGE=$BASE_IMAGE and
#                  OFFLINE=1: pip installs with --no-index --find-links from the wheelhouse.
# Each step prints its duration. Run it again: it redoes only what changed (podman's layer cache).
# ops/image/check.sh then checks the image; `make image` runs both.
#
# Env: IMAGE (localhost/lateral-dynamics:latest), BASE_IMAGE (localhost/bookworm-python:3.11),
#      DEBIAN_MIRROR (http://deb.debian.org/debian), DEBIAN_SECURITY_MIRROR
#      (http://deb.debian.org/debian-security), PYTHON (python3.11, or python3: the host's pip),
#      REBUILD_BASE=1 (make the base again), REFRESH_WHEELS=1 (download the wheelhouse again).
set -euo pipefail
cd "$(dirname "$0")/../.."

IMAGE=${IMAGE:-localhost/lateral-dynamics:latest}
BASE_IMAGE=${BASE_IMAGE:-localhost/bookworm-python:3.11}
DEBIAN_MIRROR=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
DEBIAN_SECURITY_MIRROR=${DEBIAN_SECURITY_MIRROR:-http://deb.debian.org/debian-security}
WHEELHOUSE=ops/image/wheelhouse
if [ -z "${PYTHON:-}" ]; then
    PYTHON=$(command -v python3.11 || command -v python3)
fi

TOTAL_START=$(date +%s%N)
STEP_START=$TOTAL_START
seconds() { local ns=$(( $(date +%s%N) - $1 )); printf '%d.%d s' $((ns / 1000000000)) $((ns / 100000000 % 10)); }
step() { STEP_START=$(date +%s%N); printf '== %s\n' "$*"; }
done_step() { printf '   %s: %s\n' "${1:-done}" "$(seconds "$STEP_START")"; }

step "1/4 tools"
missing=()
command -v podman >/dev/null || missing+=(podman)
command -v mmdebstrap >/dev/null || missing+=(mmdebstrap)
command -v curl >/dev/null || missing+=(curl)
if [ ${#missing[@]} -gt 0 ]; then
    echo "   installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi
echo "   $(podman --version), mmdebstrap $(mmdebstrap --version | awk '{print $2}'), $("$PYTHON" --version)"
done_step

step "2/4 base image $BASE_IMAGE"
if [ "${REBUILD_BASE:-}" != 1 ] && podman image exists "$BASE_IMAGE"; then
    echo "   exists ($(podman image inspect --format '{{.Created}}' "$BASE_IMAGE")); REBUILD_BASE=1 makes it again"
    done_step "kept"
else
    # minbase: apt, dpkg, passwd (useradd) and the essential set; no docs or man pages.
    mmdebstrap --variant=minbase --components=main \
        --include=python3.11,python3-venv,ca-certificates \
        --aptopt='Acquire::Retries "5"' \
        --dpkgopt='path-exclude=/usr/share/man/*' \
        --dpkgopt='path-exclude=/usr/share/doc/*' \
        --dpkgopt='path-include=/usr/share/doc/*/copyright' \
        --dpkgopt='path-exclude=/usr/share/locale/*' \
        bookworm - \
        "deb $DEBIAN_MIRROR bookworm main" \
        "deb $DEBIAN_MIRROR bookworm-updates main" \
        "deb $DEBIAN_SECURITY_MIRROR bookworm-security main" \
        | podman import --quiet --change 'CMD ["/bin/bash"]' \
            --message "mmdebstrap bookworm minbase + python3.11" - "$BASE_IMAGE" >/dev/null
    echo "   $(podman image inspect --format '{{.Size}}' "$BASE_IMAGE" | awk '{printf "%.0f MB", $1 / 1e6}')"
    done_step "made"
fi

step "3/4 wheelhouse $WHEELHOUSE"
mkdir -p "$WHEELHOUSE"
# The project's own wheel, from a clean copy of this tree (no build/ or egg-info left here).
SRC=$(mktemp -d)
trap 'rm -rf "$SRC"' EXIT
tar --exclude=__pycache__ --exclude='*.pyc' -cf - pyproject.toml README.md app | tar -xf - -C "$SRC"
# A fixed SOURCE_DATE_EPOCH makes the wheel's bytes depend on its content only, and the wheel
# is replaced only when they differ: an unchanged tree keeps podman's cached layers.
SOURCE_DATE_EPOCH=315532800 "$PYTHON" -m pip wheel --quiet --disable-pip-version-check \
    --no-deps --wheel-dir "$SRC/wheel" "$SRC"
NEW_WHEEL=$(ls "$SRC"/wheel/lateral_dynamics-*.whl)
PROJECT_WHEEL="$WHEELHOUSE/$(basename "$NEW_WHEEL")"
if cmp -s "$NEW_WHEEL" "$PROJECT_WHEEL"; then
    echo "   $(basename "$PROJECT_WHEEL") unchanged"
else
    rm -f "$WHEELHOUSE"/lateral_dynamics-*.whl
    cp "$NEW_WHEEL" "$PROJECT_WHEEL"
    echo "   $(basename "$PROJECT_WHEEL") built"
fi
# Its dependencies, for the image's Python and platform whatever the host's are.
STAMP="$WHEELHOUSE/.stamp"
WANT=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ "${REFRESH_WHEELS:-}" != 1 ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$WANT" ]; then
    echo "   dependencies kept (pyproject.toml unchanged; REFRESH_WHEELS=1 downloads them again)"
else
    [ "${REFRESH_WHEELS:-}" = 1 ] && find "$WHEELHOUSE" -name '*.whl' ! -name 'lateral_dynamics-*' -delete
    case "$(uname -m)" in
        x86_64) ARCH=x86_64 ;; aarch64) ARCH=aarch64 ;; *) echo "unsupported $(uname -m)" >&2; exit 1 ;;
    esac
    # bookworm's glibc is 2.36: any manylinux wheel up to 2.36 runs on the base (pip does not
    # expand a --platform manylinux_2_36 to the older tags itself).
    platforms=()
    for minor in $(seq 36 -1 5); do platforms+=(--platform "manylinux_2_${minor}_$ARCH"); done
    for legacy in manylinux2014 manylinux2010 manylinux1; do platforms+=(--platform "${legacy}_$ARCH"); done
    "$PYTHON" -m pip download --quiet --disable-pip-version-check --dest "$WHEELHOUSE" \
        --only-binary=:all: --implementation cp --python-version 3.11 \
        --abi cp311 --abi abi3 --abi none "${platforms[@]}" --platform any \
        "$PROJECT_WHEEL[service,jsbsim]" 2> >(grep -v "^WARNING: Location 'file:" >&2)
    echo "$WANT" >"$STAMP"
fi
echo "   $(find "$WHEELHOUSE" -name '*.whl' | wc -l) wheels, $(du -sh "$WHEELHOUSE" | cut -f1)"
done_step

step "4/4 podman build $IMAGE (--isolation chroot, no network, from $BASE_IMAGE)"
# unshare --net: the build sees only a down loopback, so anything it tried to fetch would fail.
# The build stage (the venv) is tagged too, so that pruning this project's untagged images of
# earlier builds keeps the layer cache of the next one.
build() {
    unshare --net -- podman build --quiet --isolation chroot --format docker --pull=never \
        --ignorefile ops/image/containerignore \
        --build-arg BASE_IMAGE="$BASE_IMAGE" --build-arg OFFLINE=1 --file Dockerfile "$@" . >/dev/null
}
build --target build --tag "${IMAGE%:*}-build:${IMAGE##*:}"
build --tag "$IMAGE"
podman image prune --force --filter label=org.opencontainers.image.title=lateral-dynamics >/dev/null
echo "   $(podman image inspect --format '{{.Id}} {{.Size}}' "$IMAGE" | awk '{printf "%.12s, %.0f MB", $1, $2 / 1e6}')"
done_step

echo "== built $IMAGE in $(seconds "$TOTAL_START")"
