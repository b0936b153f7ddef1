/* A monotonic wall clock where POSIX has one, else the processor clock of ISO C. */
#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 199309L
#endif

#include "timer.h"

#include <time.h>
#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

double fbf__seconds(void)
{
#if defined(_POSIX_TIMERS) && _POSIX_TIMERS > 0 && defined(CLOCK_MONOTONIC)
    struct timespec t;
    if (clock_gettime(CLOCK_MONOTONIC, &t) == 0) return (double)t.tv_sec + 1e-9 * t.tv_nsec;
#endif
    return (double)clock() / CLOCKS_PER_SEC;
}
