//! A memory hint: the simulator's large arrays on 2 MiB pages.
//!
//! At N = 10^6 the records (128 MB), the cell heads and the queue are far beyond the TLB's reach
//! on 4 KiB pages, and the neighbour visits of a scan each pay a page walk on top of the cache
//! miss. Where the kernel leaves transparent huge pages to the program (`madvise` mode, the
//! default here) [`advise_huge`] asks for them on the 2 MiB-aligned inside of a buffer. It is a
//! hint only: it changes no value, and where it is refused (another kernel, another OS) nothing
//! happens.

/// The size of a huge page on x86-64 and aarch64 Linux.
const HUGE: usize = 2 << 20;

/// Asks for `buf`'s memory on huge pages: the aligned inside of the buffer is marked for huge
/// pages (future faults) and what is already there is collapsed into them now.
pub(crate) fn advise_huge<T>(buf: &[T]) {
    let start = buf.as_ptr() as usize;
    let end = start + std::mem::size_of_val(buf);
    let (lo, hi) = (start.next_multiple_of(HUGE), end / HUGE * HUGE);
    if hi <= lo {
        return;
    }
    #[cfg(target_os = "linux")]
    // SAFETY: madvise with these advices only changes how the kernel backs the pages of a range
    // inside a live allocation of ours; it never changes their contents, and a refusal is an
    // error code we ignore.
    unsafe {
        let p = lo as *mut libc::c_void;
        libc::madvise(p, hi - lo, libc::MADV_HUGEPAGE);
        #[cfg(target_env = "gnu")]
        libc::madvise(p, hi - lo, libc::MADV_COLLAPSE);
    }
}
