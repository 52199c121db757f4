#!/usr/bin/env bash
# Installs the browser page's npm libraries (uPlot, jsfive) exactly as pinned in web/package-lock.json.
#   bash scripts/install-web-deps.sh [DIR]   # npm ci in DIR (default: web/); the build uses build/web/npm
# node_modules is never committed; the build copies the libraries' dist files next to the page.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-$root/web}"
if ! command -v npm >/dev/null 2>&1; then
  echo "install-web-deps: npm is not installed (bash scripts/install-deps.sh installs nodejs and npm)" >&2
  exit 1
fi
mkdir -p "$dir"
if [[ "$(cd "$dir" && pwd)" != "$root/web" ]]; then
  cp "$root/web/package.json" "$root/web/package-lock.json" "$dir/"
fi
cd "$dir"
npm ci --no-audit --no-fund --loglevel=error
