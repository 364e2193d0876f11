# learning: networks on Eigen, PPO/MAPPO/IPPO and QMIX/IQL over the multi-agent task
# interface. Depends on Eigen and the header-only core (the random engine and the assert it
# shares with des), never on des.
find_package(OpenMP REQUIRED)
cosearch_add_module(NAME learning
  SOURCES
    nn/gemm_avx512.cpp
    nn/gemm_avx2.cpp
    nn/gemm_eigen.cpp
    nn/layers.cpp
    nn/net.cpp
    nn/categorical.cpp
    nn/optim.cpp
    rollout.cpp
    trace_store.cpp
    checkpoint.cpp
    algo/gae.cpp
    algo/ppo.cpp
    algo/ppo_checkpoint.cpp
    algo/mixer.cpp
    algo/qmix.cpp
    algo/replay.cpp
    trainer.cpp
    policy.cpp
    parallel.cpp
  DEPS core
  LIBS Eigen3::Eigen OpenMP::OpenMP_CXX)
# GCC 12 reports false "may be used uninitialized" inside Eigen's AVX-512 intrinsics
# (avx512fintrin.h) under -O3 -march=native; it is not our code, so it is silenced for
# learning and for the code that includes its headers.
target_compile_options(cosearch_learning PUBLIC
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# The fuzz build (clang, ASan + UBSan + coverage) spends 80-95 s on the register-blocked
# kernels alone, the longest step of CI's fuzz stage. The fuzzers drive the scenario parser
# and the server protocol, not the arithmetic, so those files are left uninstrumented there
# (mixing instrumented and plain objects is supported by ASan).
if(COSEARCH_FUZZ AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set_source_files_properties(nn/gemm_avx512.cpp nn/gemm_avx2.cpp
    PROPERTIES COMPILE_OPTIONS -fno-sanitize=all)
endif()
