#pragma once

#include <cstdio>
#include <cstdlib>

/// COSEARCH_ASSERT(cond, "what went wrong"): a check on programmer mistakes in every layer
/// (learning's too), active in Debug and sanitizer builds (COSEARCH_ENABLE_ASSERTS). Never
/// used on user input: bad input throws cosearch::InputError (learning: learning::Error).
#if defined(COSEARCH_ENABLE_ASSERTS)
#define COSEARCH_ASSERT(cond, msg)                                                               \
  do {                                                                                           \
    if (!(cond)) {                                                                               \
      std::fprintf(stderr, "%s:%d: assertion failed: %s: %s\n", __FILE__, __LINE__, #cond, msg); \
      std::abort();                                                                              \
    }                                                                                            \
  } while (0)
#else
#define COSEARCH_ASSERT(cond, msg) \
  do {                             \
    (void)sizeof(cond);            \
  } while (0)
#endif
