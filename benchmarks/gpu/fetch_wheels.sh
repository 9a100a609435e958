#!/usr/bin/env bash
# Wheels of sphidem's dependencies that the GPU machines' image lacks (it has numpy, scipy, numba,
# numba-cuda, cupy, scikit-image, tifffile, typer, rich, matplotlib; no network there). Run here,
# in the repository root, before a device call; the call carries .whl (ignored by git).
set -euo pipefail
grep -qx '/.whl/' .git/info/exclude 2>/dev/null || echo '/.whl/' >> .git/info/exclude
mkdir -p .whl
plat=(--platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 --platform manylinux_2_17_x86_64
      --platform manylinux2014_x86_64 --platform manylinux1_x86_64 --platform any)
for pkg in pydantic pydantic-core annotated-types typing-inspection trimesh rtree pynrrd meshio; do
  python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp \
    "${plat[@]}" -d .whl "$pkg"
done
ls -la .whl
