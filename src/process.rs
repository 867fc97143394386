//! Settings of the process the service (and its benchmarks) run in.

/// Turns transparent huge pages off for this process (Linux; elsewhere nothing).
///
/// A crossing allocates its buffers afresh (products, curves, trackers: megabytes with many
/// sections), and with huge pages each first touch of a 2 MB page has the kernel zero all of
/// it: on the project's machine that was 10-17 % of a section crossing's and an envelope's CPU
/// time. With 4 KB pages only what is touched is zeroed (the 12-mode envelope with 123 sections
/// took 15-25 % less CPU time in interleaved runs). Call it first in `main`, before the
/// computation allocates (the setting applies to the process's memory from then on).
pub fn disable_transparent_huge_pages() {
    #[cfg(target_os = "linux")]
    // SAFETY: `prctl` with `PR_SET_THP_DISABLE` and integer arguments reads no memory of
    // ours; it only sets a flag of the calling process. Its result is ignored: on a kernel
    // without the option the process keeps huge pages, which is only slower.
    unsafe {
        libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0);
    }
}
