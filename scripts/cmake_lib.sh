# Sourced by scripts/build.sh, sanitize.sh and fuzz.sh.
#
# generator_args DIR: "-G Ninja" for a new build folder when Ninja is
# installed (deps.sh installs it), nothing for an existing folder, which keeps
# the generator it was made with (CMake refuses to switch). Why Ninja: CMake's
# Makefiles start compiling a target only once every target it links is
# complete, so at the end of each library (vspring's deform.cpp alone takes
# about a minute) one of the two cores waits; Ninja holds back only the
# links (docs/formats.md, "Time").
generator_args() {
  if [ ! -f "$1/CMakeCache.txt" ] && command -v ninja >/dev/null; then echo "-G Ninja"; fi
}

# build_targets DIR: the names of the targets the build folder DIR has.
build_targets() {
  if [ -f "$1/build.ninja" ]; then
    ninja -C "$1" -t targets all | sed -n 's/^\([^ :/]*\): phony$/\1/p'
  else
    cmake --build "$1" --target help | sed -n 's/^\.\.\. \([^ ]*\).*/\1/p'
  fi
}
