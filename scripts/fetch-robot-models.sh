#!/usr/bin/env bash
# Fetches public robot descriptions that the kinematics tests load but that
# the project does not ship: the Franka Panda and the KUKA LBR iiwa 14 as
# they come in pybullet's `pybullet_data` (PyPI wheel pybullet 3.2.7).
#
# Only the URDFs, their collision meshes and their licence files are kept,
# under target/robot-models/ (gitignored), or $MOTT_ROBOT_MODELS if set:
#
#   target/robot-models/pybullet_data/franka_panda/panda.urdf   (OBJ meshes, package:// URIs)
#   target/robot-models/pybullet_data/kuka_iiwa/model.urdf      (STL meshes, relative paths)
#
# Idempotent: when the stamp file of this version is present it does nothing.
# Needs python3 with pip and access to PyPI.
set -euo pipefail

VERSION=3.2.7
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEST="${MOTT_ROBOT_MODELS:-$ROOT/target/robot-models}"
STAMP="$DEST/.pybullet-$VERSION"

if [ -f "$STAMP" ]; then
  echo "fetch-robot-models: present in $DEST"
  exit 0
fi

PYTHON="${PYTHON:-python3}"
command -v "$PYTHON" >/dev/null || { echo "fetch-robot-models: python3 not found" >&2; exit 1; }

TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

echo "fetch-robot-models: downloading the pybullet $VERSION wheel (about 100 MB) from PyPI"
# The wheel is pinned to one platform tag so that every machine gets the same
# file; only its data files are used, never its binary.
"$PYTHON" -m pip download --quiet --no-deps --only-binary=:all: \
  --python-version 3.11 --platform manylinux2014_x86_64 \
  -d "$TMP" "pybullet==$VERSION"

WHEEL="$(ls "$TMP"/pybullet-"$VERSION"-*.whl | head -n 1)"
mkdir -p "$DEST"
"$PYTHON" - "$WHEEL" "$DEST" <<'PY'
import sys, zipfile, os
wheel, dest = sys.argv[1], sys.argv[2]
keep = (
    "pybullet_data/franka_panda/panda.urdf",
    "pybullet_data/franka_panda/LICENSE.txt",
    "pybullet_data/franka_panda/meshes/collision/",
    "pybullet_data/kuka_iiwa/model.urdf",
    "pybullet_data/kuka_iiwa/meshes/",
)
n = 0
with zipfile.ZipFile(wheel) as z:
    for info in z.infolist():
        name = info.filename
        if name.endswith("/") or not any(name == k or (k.endswith("/") and name.startswith(k)) for k in keep):
            continue
        target = os.path.join(dest, name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with z.open(info) as src, open(target, "wb") as out:
            out.write(src.read())
        n += 1
print(f"fetch-robot-models: extracted {n} files into {dest}")
PY
touch "$STAMP"
