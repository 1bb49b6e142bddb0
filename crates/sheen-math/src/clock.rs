//! The calling thread's CPU time, for the workspace's benchmarks: they run
//! on a shared machine, where wall time counts other people's work.

/// Nanoseconds of CPU time the calling thread has used, from Linux's
/// per-thread CPU clock (to the nanosecond; the scheduler's statistics in
/// `/proc` move in ticks, too coarse for one bucket). Elsewhere, wall time
/// since the first call.
pub fn thread_cpu_ns() -> u64 {
    #[cfg(target_os = "linux")]
    {
        #[repr(C)]
        struct Timespec {
            sec: i64,
            nsec: i64,
        }
        extern "C" {
            fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
        }
        const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
        let mut t = Timespec { sec: 0, nsec: 0 };
        // SAFETY: `t` is a valid timespec (two 64-bit fields on 64-bit
        // Linux) for the call to fill.
        if unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0 {
            return t.sec as u64 * 1_000_000_000 + t.nsec as u64;
        }
    }
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed().as_nanos() as u64
}
