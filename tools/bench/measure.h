/*
** measure.h: what the benchmarks and the soak share to measure: clocks, the
** machine's load (printed with every figure: timings on a shared machine
** vary), and a watched daemon's /proc counters.
*/
#ifndef SKELCAL_TOOLS_MEASURE_H
#define SKELCAL_TOOLS_MEASURE_H

#include <stddef.h>

/* CLOCK_MONOTONIC (or, with SKC_BENCH_CLOCK=cpu, this thread's CPU time),
** and this thread's CPU time, in seconds. */
double skc_measure_now_s(void);
/* The clock skc_measure_now_s reads, in words. */
const char *skc_measure_clock_name(void);
double skc_measure_cpu_s(void);

/* /proc/loadavg's line into buf ("?" when unreadable). */
void skc_measure_load(char *buf, size_t cap);

/* From an open /proc/PID/io: the bytes the process has read (rchar), -1 if
** unreadable. From an open /proc/PID/syscall: 1 while it sleeps in poll() or
** ppoll(), 0 otherwise (running, or another call). */
long long skc_measure_rchar(int io_fd);
int skc_measure_in_poll(int syscall_fd);

#endif
