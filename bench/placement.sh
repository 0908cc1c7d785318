#!/usr/bin/env bash
# How far apart the machine's first two CPUs are right now: two threads pinned to CPUs 0 and 1
# bounce a counter 2,000,000 times; prints the one-way latency of a cache line written on one
# CPU and read on the other. On the project's 2-core virtual machines it reads about 30 ns at
# some moments and about 220 ns at others (the host moves the virtual CPUs), and two-thread
# timings move with it (docs/performance.md, round 18): read it before and after a two-thread
# measurement, with nothing else running (a busy CPU reads far higher). Needs a C compiler (`cc`, which Rust's linker needs too).
# Usage: bench/placement.sh [REPEATS]   (default 1). Last line: cross_core_latency_ns: X
set -euo pipefail
repeats="${1:-1}"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cat > "$dir/pingpong.c" <<'C'
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <time.h>

enum { ROUND_TRIPS = 2000000 };
static _Atomic long counter = 0;

static void pin(int cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

/* Answers every odd value with the next even one. */
static void *answer(void *unused) {
    (void)unused;
    pin(1);
    for (long i = 0; i < ROUND_TRIPS; i++) {
        while (atomic_load_explicit(&counter, memory_order_acquire) != 2 * i + 1) {}
        atomic_store_explicit(&counter, 2 * i + 2, memory_order_release);
    }
    return NULL;
}

int main(void) {
    pthread_t other;
    struct timespec start, end;
    pin(0);
    pthread_create(&other, NULL, answer, NULL);
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (long i = 0; i < ROUND_TRIPS; i++) {
        atomic_store_explicit(&counter, 2 * i + 1, memory_order_release);
        while (atomic_load_explicit(&counter, memory_order_acquire) != 2 * i + 2) {}
    }
    clock_gettime(CLOCK_MONOTONIC, &end);
    pthread_join(other, NULL);
    double ns = ((end.tv_sec - start.tv_sec) * 1e9 + (end.tv_nsec - start.tv_nsec)) / ROUND_TRIPS / 2.0;
    printf("%.1f\n", ns);
    return 0;
}
C
cc -O2 -pthread "$dir/pingpong.c" -o "$dir/pingpong"
for _ in $(seq "$repeats"); do
    echo "cross_core_latency_ns: $("$dir/pingpong")"
done
