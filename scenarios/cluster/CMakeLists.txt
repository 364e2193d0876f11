# The cluster room (scenarios/cluster): `mpirun -np N cosearch sweep|study` spreads a grid's
# cells over MPI ranks, rank 0 alone writing the database (docs/CLUSTER.md). Without MPI
# (COSEARCH_MPI, cmake/CosearchMpi.cmake) only place.cpp's check is built: under mpirun with
# several ranks the commands say how to get MPI.
set(cluster_sources place.cpp part_file.cpp study_mpi.cpp)
if(COSEARCH_HAVE_MPI)
  list(APPEND cluster_sources dispatch_mpi.cpp)
  set(cluster_libs cosearch::mpi)
else()
  list(APPEND cluster_sources dispatch_none.cpp)
  set(cluster_libs)
endif()
cosearch_add_module(NAME cluster
  SOURCES ${cluster_sources}
  DEPS study analysis des
  LIBS ${cluster_libs})
