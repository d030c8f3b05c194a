# Every third-party dependency of Segue is found here, and only here.
# All of them come from Debian packages; nothing is downloaded at build time.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

# libsndfile, PortAudio, Rubber Band and libebur128 ship pkg-config files only.
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)
set(SEGUE_HAVE_RUBBERBAND OFF)
if(SEGUE_WITH_RUBBERBAND)
  pkg_check_modules(RUBBERBAND REQUIRED IMPORTED_TARGET rubberband)
  set(SEGUE_HAVE_RUBBERBAND ON)
endif()
message(STATUS "Segue: loops stretched by Rubber Band: ${SEGUE_HAVE_RUBBERBAND} (OFF: varispeed)")
pkg_check_modules(EBUR128 REQUIRED IMPORTED_TARGET libebur128)
# SOFA (AES69) HRTF data sets for binaural rendering (core/src/spatial/Hrtf.cpp): libmysofa (Debian
# libmysofa-dev, pkg-config libmysofa) reads and checks them; its runtime package libmysofa1 installs the
# MIT KEMAR set, /usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa.
pkg_check_modules(MYSOFA REQUIRED IMPORTED_TARGET libmysofa)
# LV2 hosting (plugins/lv2): lilv (Debian liblilv-dev) and the LV2 headers (lv2-dev).
pkg_check_modules(LILV REQUIRED IMPORTED_TARGET lilv-0)

# The CLI quiets ALSA's and JACK's messages on machines without sound hardware (PortAudio's back ends;
# Debian libasound2-dev and libjack-jackd2-dev, both pulled in by portaudio19-dev). PNG pictures of
# `segue compare --diff-png` are written through libpng (libpng-dev).
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
pkg_check_modules(JACK REQUIRED IMPORTED_TARGET jack)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
# Its labels through FreeType (libfreetype-dev) in DejaVu Sans (fonts-dejavu-core, read at run time), its
# spectrograms through kissfft (libkissfft-dev).
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)

# `segue monitor` serves its page through cpp-httplib (Debian libcpp-httplib-dev: httplib.h and
# libcpp-httplib). Optional: without it the CLI is built with a monitor command that says so.
set(SEGUE_HAVE_HTTPLIB OFF)
if(SEGUE_WITH_MONITOR)
  pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
  if(HTTPLIB_FOUND)
    set(SEGUE_HAVE_HTTPLIB ON)
  endif()
endif()
message(STATUS "Segue: segue monitor (cpp-httplib): ${SEGUE_HAVE_HTTPLIB}")

find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)

if(SEGUE_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
endif()

# Optional: OpenAL Soft, only as a reference point in `segue bench mixer` and `segue bench binaural`.
set(SEGUE_HAVE_OPENAL OFF)
if(SEGUE_WITH_OPENAL)
  pkg_check_modules(OPENAL QUIET IMPORTED_TARGET openal)
  if(OPENAL_FOUND)
    set(SEGUE_HAVE_OPENAL ON)
  endif()
endif()
message(STATUS "Segue: OpenAL Soft comparison in bench mixer and binaural: ${SEGUE_HAVE_OPENAL}")
