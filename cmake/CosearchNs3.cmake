# ns-3 (Debian 12: libns3-dev 3.37), optional, used only by `cosearch bench des --ns3`.
#   COSEARCH_NS3=AUTO  use it when found (default)
#   COSEARCH_NS3=ON    fail the configure when it is missing
#   COSEARCH_NS3=OFF   never use it
# Sets COSEARCH_HAVE_NS3 and, when true, the imported target cosearch::ns3_core.
#
# Found as a plain header and library on purpose. Debian's CMake package cannot be used:
# find_package(ns3) aborts the configure (a FATAL_ERROR that AUTO could not recover from)
# because ns3Targets.cmake checks for /usr/libexec/ns3/ns3.37-raw-sock-creator, which no
# package ships; and its targets, like the pkg-config files (ns3-core.pc has "-I/usr;"),
# link /usr/lib/<arch>/libgsl.so, which only libgsl-dev provides. The benchmark needs
# ns3/core-module.h and libns3-core only; libns3-core.so finds its own libgsl.so.27.
set(COSEARCH_NS3 AUTO CACHE STRING
  "Build `bench des --ns3` against ns-3 (libns3-dev): AUTO (when found), ON (required), OFF")
set_property(CACHE COSEARCH_NS3 PROPERTY STRINGS AUTO ON OFF)

set(COSEARCH_HAVE_NS3 FALSE)
string(TOUPPER "${COSEARCH_NS3}" _cosearch_ns3_mode)
if(_cosearch_ns3_mode STREQUAL "AUTO" OR COSEARCH_NS3)
  find_path(COSEARCH_NS3_INCLUDE_DIR ns3/core-module.h
    DOC "directory holding ns3/core-module.h (libns3-dev)")
  # Debian names it libns3-core.so; an upstream install libns3.37-core-<profile>.so.
  find_library(COSEARCH_NS3_CORE_LIBRARY
    NAMES ns3-core ns3.37-core-optimized ns3.37-core-release ns3.37-core-default ns3.37-core
    DOC "ns-3's core library (libns3-dev)")
  if(EXISTS "${COSEARCH_NS3_INCLUDE_DIR}/ns3/core-module.h" AND EXISTS "${COSEARCH_NS3_CORE_LIBRARY}")
    set(COSEARCH_HAVE_NS3 TRUE)
    set(_cosearch_ns3_version "unknown version")
    set(_version_h "${COSEARCH_NS3_INCLUDE_DIR}/ns3/version-defines.h")
    if(EXISTS "${_version_h}")
      file(STRINGS "${_version_h}" _major REGEX "^#define NS3_VERSION_MAJOR [0-9]+")
      file(STRINGS "${_version_h}" _minor REGEX "^#define NS3_VERSION_MINOR [0-9]+")
      string(REGEX REPLACE ".* " "" _major "${_major}")
      string(REGEX REPLACE ".* " "" _minor "${_minor}")
      set(_cosearch_ns3_version "${_major}.${_minor}")
    endif()
    add_library(cosearch::ns3_core UNKNOWN IMPORTED)
    set_target_properties(cosearch::ns3_core PROPERTIES
      IMPORTED_LOCATION "${COSEARCH_NS3_CORE_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${COSEARCH_NS3_INCLUDE_DIR}")
    message(STATUS "ns-3: ${_cosearch_ns3_version}, ${COSEARCH_NS3_CORE_LIBRARY} "
      "(`bench des --ns3` enabled)")
  elseif(_cosearch_ns3_mode STREQUAL "AUTO")
    message(STATUS "ns-3: not found (`bench des --ns3` disabled; apt-get install libns3-dev)")
  else()
    message(FATAL_ERROR "COSEARCH_NS3=${COSEARCH_NS3} but ns-3 was not found "
      "(header ns3/core-module.h: ${COSEARCH_NS3_INCLUDE_DIR}, library libns3-core: "
      "${COSEARCH_NS3_CORE_LIBRARY}). Install it with `sudo apt-get install libns3-dev`, "
      "or configure with -DCOSEARCH_NS3=AUTO or OFF.")
  endif()
else()
  message(STATUS "ns-3: off (COSEARCH_NS3=${COSEARCH_NS3})")
endif()
