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

/// A large array that asks for huge pages wherever it is made: from a `Vec`, by `collect`, or as a
/// clone (a clone is new memory, which the hint has not seen). It derefs to its `Vec`; growing
/// it past its capacity moves it to memory without the hint, so it is for arrays of fixed size.
#[derive(Debug, Default, PartialEq)]
pub(crate) struct Big<T>(Vec<T>);

impl<T> From<Vec<T>> for Big<T> {
    fn from(v: Vec<T>) -> Self {
        advise_huge(&v);
        Big(v)
    }
}

impl<T: Clone> Clone for Big<T> {
    fn clone(&self) -> Self {
        Big::from(self.0.clone())
    }
}

impl<T> FromIterator<T> for Big<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        Big::from(iter.into_iter().collect::<Vec<T>>())
    }
}

impl<T> std::ops::Deref for Big<T> {
    type Target = Vec<T>;
    fn deref(&self) -> &Vec<T> {
        &self.0
    }
}

impl<T> std::ops::DerefMut for Big<T> {
    fn deref_mut(&mut self) -> &mut Vec<T> {
        &mut self.0
    }
}

impl<'a, T> IntoIterator for &'a Big<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl<'a, T> IntoIterator for &'a mut Big<T> {
    type Item = &'a mut T;
    type IntoIter = std::slice::IterMut<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter_mut()
    }
}
