#!/bin/sh
# Rebuilds three-bundle.min.js from the npm packages (run by hand when three.js is updated;
# the build and the tests use the committed bundle and need no npm):
#   sh assets/three/build.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$here/entry.js" "$work/"
cd "$work"
npm init -y >/dev/null
npm install --silent three@0.187.0 esbuild@0.28.2
npx esbuild entry.js --bundle --minify --format=iife --global-name=PG3 --legal-comments=none \
  --outfile="$here/three-bundle.min.js"
cp node_modules/three/LICENSE "$here/LICENSE"
