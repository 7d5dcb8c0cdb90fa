#!/usr/bin/env bash
# scripts/apt-mirrors: the container build takes its Debian mirrors from apt's own
# configuration (one-line and deb822 files, disabled entries skipped), or from the overrides.
set -euo pipefail
src=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
mkdir -p "$root/etc/apt/sources.list.d"
run() { APT_MIRRORS_ROOT=$root "$src/scripts/apt-mirrors"; }

# Nothing configured: a clear refusal naming the override.
if out=$(run 2>&1); then fail "no sources, yet: $out"; fi
grep -q DEBIAN_MIRROR <<< "$out" || fail "the refusal does not name DEBIAN_MIRROR: $out"

# deb822, with a disabled stanza first and another vendor's repository.
cat > "$root/etc/apt/sources.list.d/debian.sources" << 'EOT'
Types: deb
URIs: http://disabled.example/debian
Suites: bookworm
Components: main
Enabled: no

Types: deb
# a comment
URIs: http://mirror.example/debian/
Suites: bookworm bookworm-updates
Components: main

Types: deb
URIs: http://security.example/debian-security
Suites: bookworm-security
Components: main
EOT
cat > "$root/etc/apt/sources.list.d/vendor.list" << 'EOT'
deb [signed-by=/k.gpg] https://vendor.example/apt nodistro main
EOT
out=$(run)
[ "$out" = $'main http://mirror.example/debian\nsecurity http://security.example/debian-security' ] ||
  fail "deb822: $out"

# The one-line format in sources.list comes first, as apt reads it.
echo "deb http://oneline.example/debian bookworm main" > "$root/etc/apt/sources.list"
[ "$(run | head -1)" = "main http://oneline.example/debian" ] || fail "one-line: $(run)"

# Overrides win.
out=$(DEBIAN_MIRROR=http://a/debian DEBIAN_SECURITY_MIRROR=http://b/sec APT_MIRRORS_ROOT=$root \
  "$src/scripts/apt-mirrors")
[ "$out" = $'main http://a/debian\nsecurity http://b/sec' ] || fail "overrides: $out"
echo "apt-mirrors: ok"
