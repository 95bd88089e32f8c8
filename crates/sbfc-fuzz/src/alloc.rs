//! [`CountingAlloc`]: the system allocator with a count of live bytes, so that the driver can
//! see an input's peak memory. A binary installs it with
//! `#[global_allocator] static A: CountingAlloc = CountingAlloc;`.
//!
//! Past [`HARD_CAP`] an allocation fails (the process aborts with Rust's "memory allocation
//! failed"), after the input being run is printed: the driver's limit ([`Limits::memory`],
//! 1 GB) is checked after each input, the hard cap keeps a runaway input from taking the
//! machine first.
//!
//! [`Limits::memory`]: crate::Limits::memory

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::sync::atomic::{AtomicPtr, AtomicUsize, Ordering::Relaxed};

/// Live bytes above which an allocation fails (4 GiB).
pub const HARD_CAP: usize = 4 << 30;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static INSTALLED: AtomicUsize = AtomicUsize::new(0);
// The input being run, printed if the hard cap is hit (set by the driver).
static INPUT: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
static INPUT_LEN: AtomicUsize = AtomicUsize::new(0);

/// The system allocator, counting live bytes.
pub struct CountingAlloc;

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        counted(layout, |l| unsafe { System.alloc(l) })
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        counted(layout, |l| unsafe { System.alloc_zeroed(l) })
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() && !grow(new_size - layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            if new_size > layout.size() {
                LIVE.fetch_sub(new_size - layout.size(), Relaxed);
            }
        } else if new_size < layout.size() {
            LIVE.fetch_sub(layout.size() - new_size, Relaxed);
        }
        p
    }
}

/// `alloc(layout)`, its bytes counted live if it succeeds; null past the hard cap.
fn counted(layout: Layout, alloc: impl FnOnce(Layout) -> *mut u8) -> *mut u8 {
    if !grow(layout.size()) {
        return std::ptr::null_mut();
    }
    let p = alloc(layout);
    if p.is_null() {
        LIVE.fetch_sub(layout.size(), Relaxed);
    }
    p
}

/// Counts `bytes` more live; false (and nothing counted) past the hard cap.
fn grow(bytes: usize) -> bool {
    INSTALLED.store(1, Relaxed);
    let live = LIVE.fetch_add(bytes, Relaxed) + bytes;
    if live > HARD_CAP {
        LIVE.fetch_sub(bytes, Relaxed);
        report_hard_cap(bytes);
        return false;
    }
    PEAK.fetch_max(live, Relaxed);
    true
}

/// Prints the input being run before the process aborts. Writes straight to stderr, which
/// does not allocate.
#[cold]
fn report_hard_cap(bytes: usize) {
    let mut err = std::io::stderr().lock();
    let _ = write!(
        err,
        "\nsbfc-fuzz: an allocation of {bytes} bytes would pass the hard cap of {HARD_CAP} \
         live bytes; the input being run was:\n"
    );
    let (p, n) = (INPUT.load(Relaxed), INPUT_LEN.load(Relaxed));
    if !p.is_null() {
        // SAFETY: the driver keeps the input alive while it is registered.
        let input = unsafe { std::slice::from_raw_parts(p, n) };
        let _ = err.write_all(input);
    }
    let _ = writeln!(err, "\n(end of input)");
}

/// Whether [`CountingAlloc`] is the global allocator (it has counted an allocation).
pub fn installed() -> bool {
    INSTALLED.load(Relaxed) == 1
}

/// Starts counting an input: its peak is measured from the live bytes now.
pub(crate) fn start(input: &[u8]) -> usize {
    INPUT.store(input.as_ptr().cast_mut(), Relaxed);
    INPUT_LEN.store(input.len(), Relaxed);
    let live = LIVE.load(Relaxed);
    PEAK.store(live, Relaxed);
    live
}

/// The input's peak live bytes above `base` (from [`start`]); forgets the input.
pub(crate) fn finish(base: usize) -> usize {
    INPUT.store(std::ptr::null_mut(), Relaxed);
    INPUT_LEN.store(0, Relaxed);
    PEAK.load(Relaxed).saturating_sub(base)
}
