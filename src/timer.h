/* A monotonic clock for fbf_timings (src/timer.c). */
#ifndef FBF_TIMER_H
#define FBF_TIMER_H

/* Seconds of a monotonic clock (wall clock where POSIX has one, else the processor clock). */
double fbf__seconds(void);

#endif
