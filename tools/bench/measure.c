/* measure.c: clocks, load and /proc counters for the benchmarks (measure.h). */
#define _GNU_SOURCE /* SYS_poll, SYS_ppoll */
#include "measure.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

static double seconds(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* SKC_BENCH_CLOCK=cpu: the calling thread's CPU time instead of the
** monotonic clock, for the CPU-bound benchmarks on a shared machine (time
** spent descheduled is not counted; what other processes do to the caches
** still is). Read once, on the first call. */
static int cpu_clock = -1;

static int use_cpu_clock(void)
{
    if (cpu_clock < 0) {
        const char *e = getenv("SKC_BENCH_CLOCK");
        cpu_clock = e && strcmp(e, "cpu") == 0;
    }
    return cpu_clock;
}

double skc_measure_now_s(void)
{
    return seconds(use_cpu_clock() ? CLOCK_THREAD_CPUTIME_ID : CLOCK_MONOTONIC);
}

const char *skc_measure_clock_name(void)
{
    return use_cpu_clock() ? "the thread's CPU time (SKC_BENCH_CLOCK=cpu)" : "wall (monotonic)";
}

double skc_measure_cpu_s(void)
{
    return seconds(CLOCK_THREAD_CPUTIME_ID);
}

void skc_measure_load(char *buf, size_t cap)
{
    snprintf(buf, cap, "?");
    FILE *f = fopen("/proc/loadavg", "r");
    if (!f)
        return;
    if (!fgets(buf, (int)cap, f))
        buf[0] = '\0';
    buf[strcspn(buf, "\n")] = '\0';
    fclose(f);
}

long long skc_measure_rchar(int io_fd)
{
    char buf[512];
    ssize_t n = pread(io_fd, buf, sizeof buf - 1, 0);
    if (n <= 0)
        return -1;
    buf[n] = '\0';
    const char *p = strstr(buf, "rchar:");
    return p ? atoll(p + 6) : -1;
}

int skc_measure_in_poll(int syscall_fd)
{
    char buf[256];
    ssize_t n = pread(syscall_fd, buf, sizeof buf - 1, 0);
    if (n <= 0 || buf[0] < '0' || buf[0] > '9')
        return 0; /* "running" */
    buf[n] = '\0';
    long nr = strtol(buf, NULL, 10);
#ifdef SYS_poll
    if (nr == SYS_poll)
        return 1;
#endif
#ifdef SYS_ppoll
    if (nr == SYS_ppoll)
        return 1;
#endif
    return 0;
}
