#pragma once

#include <cstdio>
#include <cstdlib>

/// COSEARCH_LEARNING_ASSERT(cond, "what went wrong"): learning's own check on programmer
/// mistakes (learning may not include des/assert.h), active in Debug and sanitizer builds
/// (COSEARCH_ENABLE_ASSERTS). Never used on user input: bad input throws learning::Error.
#if defined(COSEARCH_ENABLE_ASSERTS)
#define COSEARCH_LEARNING_ASSERT(cond, msg)                                               \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "%s:%d: assertion failed: %s: %s\n", __FILE__, __LINE__, #cond, \
                   msg);                                                                  \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)
#else
#define COSEARCH_LEARNING_ASSERT(cond, msg) \
  do {                                      \
    (void)sizeof(cond);                     \
  } while (0)
#endif
