#!/usr/bin/env bash
# Configures and builds velopose (Release) into build/. Used by tools/run.sh and tools/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"

# The Python package velopose (build/python/velopose): as root, a velopose.pth naming build/python in the
# /usr/local/lib/python3.X/dist-packages that Debian's /usr/bin/python3 reads, so `import velopose` finds this build.
# Written only when it names another folder or is not there; said on stderr (tools/run.sh keeps stderr).
if [ -d build/python/velopose ] && [ -x /usr/bin/python3 ]; then
  python_dir="$PWD/build/python"
  if [ "$(id -u)" -eq 0 ]; then
    site=$(/usr/bin/python3 -c \
      'import site; print(next((p for p in site.getsitepackages() if p.startswith("/usr/local/")), ""))')
    if [ -n "$site" ] && [ "$(cat "$site/velopose.pth" 2>/dev/null)" != "$python_dir" ]; then
      mkdir -p "$site"
      printf '%s\n' "$python_dir" > "$site/velopose.pth"
      echo "velopose build: wrote $site/velopose.pth ($python_dir): /usr/bin/python3 imports velopose from it" >&2
    fi
  else
    echo "velopose build: import velopose with PYTHONPATH=$python_dir (as root, tools/build.sh writes a velopose.pth)"
  fi
fi
