#!/usr/bin/env bash
# Regenerates the key reference of docs/config.md from the key table (io/src/config_table.hpp) with
# `liuw config --markdown` (test ConfigYaml.DocsCarryTheGeneratedReference fails when it is stale).
# Usage: bash scripts/config-docs.sh [path/to/liuw]   (default: build/apps/liuw)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LIUW="${1:-$ROOT/build/apps/liuw}"
/usr/bin/python3 - "$LIUW" "$ROOT/docs/config.md" <<'PY'
import subprocess, sys
liuw, doc = sys.argv[1], sys.argv[2]
ref = subprocess.run([liuw, "config", "--markdown"], check=True, capture_output=True, text=True).stdout
text = open(doc).read()
begin, end = "<!-- BEGIN GENERATED: liuw config --markdown -->\n", "<!-- END GENERATED -->"
b, e = text.index(begin) + len(begin), text.index(end)
open(doc, "w").write(text[:b] + ref + text[e:])
print("docs/config.md: reference regenerated")
PY
