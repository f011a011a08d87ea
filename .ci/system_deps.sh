#!/usr/bin/env bash
# The system packages SkillKG-Gym needs (Debian/Ubuntu names), installed when missing:
# EGL/OSMesa for offscreen MuJoCo rendering, Java 17 and Maven for the Neo4j test server,
# WordNet (wordnet-base) for the rules extractor, the SPARQL export and alignment.
# `make venv` (and so `make leaderboard`, `make test` and .ci/run) calls it; it does nothing
# when everything is there, installs with apt-get as root (or with sudo), and otherwise
# prints the apt-get line to run and fails.
set -euo pipefail

missing=()
ldconfig -p | grep -q 'libEGL.so.1' || missing+=(libegl1 libegl-mesa0)
ldconfig -p | grep -q 'libGL.so.1' || missing+=(libgl1)
ldconfig -p | grep -q 'libOSMesa.so' || missing+=(libosmesa6)
command -v java >/dev/null || missing+=(openjdk-17-jre-headless)
command -v mvn >/dev/null || missing+=(maven)
[ -f /usr/share/wordnet/data.noun ] || missing+=(wordnet-base)
[ ${#missing[@]} -eq 0 ] && exit 0

echo "==> installing system packages: ${missing[*]}"
if [ "$(id -u)" = 0 ]; then
  apt=(apt-get)
elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
  apt=(sudo apt-get)
else
  echo "error: missing system packages; run: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
"${apt[@]}" update -qq
DEBIAN_FRONTEND=noninteractive "${apt[@]}" install -y -qq "${missing[@]}"
