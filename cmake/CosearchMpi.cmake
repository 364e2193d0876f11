# MPI (Debian 12: libboost-mpi-dev on Open MPI 4.1, openmpi-bin for mpirun), optional, used by
# `mpirun -np N cosearch sweep|study` (scenarios/cluster, docs/CLUSTER.md).
#   COSEARCH_MPI=AUTO  use it when found (default)
#   COSEARCH_MPI=ON    fail the configure when it is missing (CI)
#   COSEARCH_MPI=OFF   never use it: under mpirun with more than one rank, cosearch says how
#                      to get it
# Sets COSEARCH_HAVE_MPI and, when true, the interface target cosearch::mpi.
set(COSEARCH_MPI AUTO CACHE STRING
  "Spread sweeps and studies over MPI ranks (libboost-mpi-dev, openmpi-bin): AUTO, ON, OFF")
set_property(CACHE COSEARCH_MPI PROPERTY STRINGS AUTO ON OFF)

set(COSEARCH_HAVE_MPI FALSE)
string(TOUPPER "${COSEARCH_MPI}" _cosearch_mpi_mode)
if(_cosearch_mpi_mode STREQUAL "AUTO" OR COSEARCH_MPI)
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    find_package(Boost 1.74 QUIET COMPONENTS mpi serialization)
  endif()
  if(MPI_CXX_FOUND AND TARGET Boost::mpi AND TARGET Boost::serialization)
    set(COSEARCH_HAVE_MPI TRUE)
    add_library(cosearch_mpi INTERFACE)
    add_library(cosearch::mpi ALIAS cosearch_mpi)
    target_link_libraries(cosearch_mpi INTERFACE Boost::mpi Boost::serialization MPI::MPI_CXX)
    find_program(COSEARCH_MPIRUN NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE}
      DOC "mpirun, for the MPI tests")
    message(STATUS "MPI: ${MPI_CXX_LIBRARY_VERSION_STRING} (Boost.MPI ${Boost_VERSION}); "
      "mpirun ${COSEARCH_MPIRUN}")
  elseif(_cosearch_mpi_mode STREQUAL "AUTO")
    message(STATUS "MPI: not found (mpirun -np N cosearch disabled; "
      "apt-get install libboost-mpi-dev openmpi-bin)")
  else()
    message(FATAL_ERROR "COSEARCH_MPI=${COSEARCH_MPI} but MPI or Boost.MPI was not found. "
      "Install them with `sudo apt-get install libboost-mpi-dev openmpi-bin`, or configure "
      "with -DCOSEARCH_MPI=AUTO or OFF.")
  endif()
else()
  message(STATUS "MPI: off (COSEARCH_MPI=${COSEARCH_MPI})")
endif()
