//! Fixed-size zeroed arrays for the induction's large per-position tables, backed on Linux by
//! transparent huge pages.
//!
//! The engine reads its position records at random places (each replacement jumps to the
//! next occurrence of the pair), so at 10^6 symbols such an access mostly misses the TLB with
//! 4 KB pages: 36 MB of tables are 9000 pages, a second-level TLB holds one or two thousand.
//! With 2 MB pages they are 18, and the page walks and most first-touch page faults go (the
//! faults measured: BENCHMARKS.md; this VM has no TLB counters). The system's
//! setting here is `madvise`, so the memory must ask: an anonymous mapping advised
//! `MADV_HUGEPAGE` (`memmap2`), its start rounded up to a 2 MB boundary so that every page of
//! it can be huge, viewed as records through `bytemuck`. Elsewhere, or when the mapping is
//! refused, a zeroed `Vec` (same contents, same behaviour: only speed differs).

/// The size of a transparent huge page on x86_64 and aarch64 Linux (4 KB base pages).
#[cfg(target_os = "linux")]
const HUGE: usize = 2 << 20;

/// Below this many bytes a table is left to the allocator (a huge page would be mostly empty).
#[cfg(target_os = "linux")]
const WORTH_IT: usize = HUGE;

/// `len` zeroed records of `T`.
pub(super) struct Arena<T: bytemuck::Pod> {
    backing: Backing<T>,
    len: usize,
}

enum Backing<T> {
    /// The mapping and the byte offset of the records in it (the first 2 MB boundary).
    #[cfg(target_os = "linux")]
    Map(memmap2::MmapMut, usize),
    Vec(Vec<T>),
}

impl<T: bytemuck::Pod> Arena<T> {
    /// `len` records, all zero.
    pub(super) fn zeroed(len: usize) -> Self {
        #[cfg(target_os = "linux")]
        if let Some(backing) = Self::map(len) {
            return Self { backing, len };
        }
        Self {
            backing: Backing::Vec(vec![T::zeroed(); len]),
            len,
        }
    }

    #[cfg(target_os = "linux")]
    fn map(len: usize) -> Option<Backing<T>> {
        let bytes = len.checked_mul(std::mem::size_of::<T>())?;
        if bytes < WORTH_IT || std::mem::align_of::<T>() > 4096 {
            return None;
        }
        // One huge page more than needed, so the records can start on a 2 MB boundary.
        let map = memmap2::MmapMut::map_anon(bytes.checked_add(HUGE)?).ok()?;
        let offset = (map.as_ptr() as usize).wrapping_neg() % HUGE;
        // Only a hint: without it (or if the kernel has no THP) the pages are small.
        let _ = map.advise(memmap2::Advice::HugePage);
        Some(Backing::Map(map, offset))
    }

    pub(super) fn as_slice(&self) -> &[T] {
        match &self.backing {
            #[cfg(target_os = "linux")]
            Backing::Map(map, offset) => {
                let bytes = self.len * std::mem::size_of::<T>();
                // The offset is a multiple of 2 MB from a page-aligned start: aligned for T.
                bytemuck::cast_slice(&map[*offset..*offset + bytes])
            }
            Backing::Vec(v) => v,
        }
    }

    pub(super) fn as_mut_slice(&mut self) -> &mut [T] {
        match &mut self.backing {
            #[cfg(target_os = "linux")]
            Backing::Map(map, offset) => {
                let bytes = self.len * std::mem::size_of::<T>();
                bytemuck::cast_slice_mut(&mut map[*offset..*offset + bytes])
            }
            Backing::Vec(v) => v,
        }
    }
}

impl<T: bytemuck::Pod> std::ops::Deref for Arena<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        self.as_slice()
    }
}

impl<T: bytemuck::Pod> std::ops::DerefMut for Arena<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        self.as_mut_slice()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zeroed_writable_and_aligned_at_every_size() {
        for len in [0usize, 1, 1000, 300_000, 1 << 20] {
            let mut a: Arena<[u32; 4]> = Arena::zeroed(len);
            assert_eq!(a.len(), len);
            assert!(a.iter().all(|r| *r == [0; 4]));
            for (i, r) in a.iter_mut().enumerate() {
                *r = [i as u32; 4];
            }
            assert!(a.iter().enumerate().all(|(i, r)| *r == [i as u32; 4]));
            assert_eq!(a.as_ptr() as usize % std::mem::align_of::<[u32; 4]>(), 0);
            // Large tables are mapped, starting on a huge-page boundary.
            #[cfg(target_os = "linux")]
            if len * 16 >= WORTH_IT {
                assert!(
                    matches!(a.backing, Backing::Map(..)),
                    "{len} records not mapped"
                );
                assert_eq!(a.as_ptr() as usize % HUGE, 0);
            }
        }
    }
}
