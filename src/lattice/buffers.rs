//! The lattice's large arrays, kept from one lattice to the next. A cloud
//! cut into slabs builds a lattice per slab, and a method one per radius
//! step (up to 20): each would otherwise fault in tens of megabytes of
//! fresh pages, whose faults cost more than the work on them. The records
//! (then the grid) and the weights natively sit where the kernel may back
//! them with 2 MiB pages ([`Arena`]).

use std::sync::Mutex;

use super::*;

/// One lattice's arrays: the points' barycentric weights, the (key, point)
/// records (whose memory then holds the grid and the blur's spare blocks),
/// each pair's vertex, and the vertices' keys; the first two in arenas.
/// Only their lengths carry over from one lattice to the next; every
/// element a lattice reads, it has written first.
#[derive(Default)]
pub(crate) struct Buffers {
    pub(super) weights: Arena,
    pub(super) arena: Arena,
    pub(super) vertex_of: Vec<AtomicU32>,
    pub(super) keys: Vec<u64>,
}

/// Buffers for lattices built one after another or side by side: each
/// lattice takes a set and gives it back, so there are as many sets as
/// lattices ever ran at once.
#[derive(Default)]
pub(crate) struct BufferPool(Mutex<Vec<Buffers>>);

impl BufferPool {
    /// `f` with a set of buffers, given back afterwards.
    pub(crate) fn with<T>(&self, f: impl FnOnce(&mut Buffers) -> T) -> T {
        let taken = self.lock().pop();
        let mut buffers = taken.unwrap_or_default();
        let result = f(&mut buffers);
        self.lock().push(buffers);
        result
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Buffers>> {
        // A set is whole whenever it is in the pool, so a panic elsewhere
        // leaves nothing half-done in it.
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// The first `len` items of `buffer`, which grows to them if it must (made
/// anew, so nothing is copied): their values are whatever they were.
pub(super) fn first_items<T>(
    buffer: &mut Vec<T>,
    len: usize,
    fresh: impl FnMut() -> T,
) -> &mut [T] {
    if buffer.len() < len {
        // The old one goes before the new one is made.
        *buffer = Vec::new();
        buffer.resize_with(len, fresh);
    }
    &mut buffer[..len]
}

/// The weights of `points` points, D1 each, in their arena.
pub(super) fn weights_of<const D1: usize>(weights: &mut Arena, points: usize) -> &mut [[f32; D1]] {
    items_of::<f32>(weights, points * D1)
        .as_chunks_mut::<D1>()
        .0
}

/// The first `len` items of type T in `arena`: their values are whatever
/// they were.
fn items_of<T: bytemuck::Pod>(arena: &mut Arena, len: usize) -> &mut [T] {
    let items = arena.first(len.div_ceil(size_of::<u128>() / size_of::<T>()));
    &mut bytemuck::cast_slice_mut(items)[..len]
}

/// Memory for a lattice's large plain arrays: the records', then the
/// grid's; the weights'. The splat, the blur and the slice read and write
/// the grid at random, and the sort moves the records about: with 4 KiB
/// pages most of those accesses miss the TLB, and under this
/// machine's hypervisor each miss walks two sets of page tables; the
/// weights, written once a lattice, fault their pages in fewer and larger
/// (embed's faults at r = 0.11: 2.2–2.7 k → 0.1–0.6 k). The keys in one
/// too saved 0.5 k faults and no time that showed (7 interleaved runs).
/// Natively the arena is an anonymous mapping that the kernel is asked
/// (`madvise`) to back with transparent huge pages where it can; where the
/// mapping fails, and on wasm, it is a vector.
#[derive(Default)]
pub(crate) struct Arena {
    #[cfg(not(target_arch = "wasm32"))]
    mapped: Option<memmap2::MmapMut>,
    heap: Vec<u128>,
}

impl Arena {
    /// The first `len` items, the arena grown to them if it must be (made
    /// anew, so nothing is copied): their values are whatever they were.
    fn first(&mut self, len: usize) -> &mut [u128] {
        #[cfg(not(target_arch = "wasm32"))]
        {
            // One item more, for a mapping that would not start aligned.
            let bytes = (len + 1) * size_of::<u128>();
            if self.mapped.as_ref().is_none_or(|m| m.len() < bytes) {
                (self.mapped, self.heap) = (None, Vec::new());
                self.mapped = memmap2::MmapMut::map_anon(bytes).ok();
                #[cfg(target_os = "linux")]
                if let Some(mapped) = &self.mapped {
                    // Only advice: without huge pages the arena still works.
                    let _ = mapped.advise(memmap2::Advice::HugePage);
                }
            }
            if let Some(mapped) = self.mapped.as_mut() {
                let (_, items, _) = bytemuck::pod_align_to_mut::<u8, u128>(mapped);
                if items.len() >= len {
                    return &mut items[..len];
                }
            }
        }
        first_items(&mut self.heap, len, || 0)
    }
}

/// `count` records of type R in the arena.
pub(super) fn records<R: Record>(arena: &mut Arena, count: usize) -> &mut [R] {
    items_of(arena, count)
}

/// Homogeneous values (r, g, b, weight) at one vertex.
pub(super) type Homogeneous = [f32; 4];

/// The grid of `rows` zeroed rows and three spare blocks of `spare_rows`
/// rows each, in the arena, once its records are read: in the records'
/// memory, already faulted in, since a fresh grid's page faults were most
/// of the splat's time, and contend between threads.
pub(super) fn grid_and_spares(
    arena: &mut Arena,
    rows: usize,
    spare_rows: usize,
) -> (&mut [Homogeneous], [&mut [Homogeneous]; 3]) {
    let all: &mut [Homogeneous] = bytemuck::cast_slice_mut(arena.first(rows + 3 * spare_rows));
    let (grid, spare) = all.split_at_mut(rows);
    grid.fill([0.0; 4]);
    let (a, rest) = spare.split_at_mut(spare_rows);
    let (b, c) = rest.split_at_mut(spare_rows);
    (grid, [a, b, c])
}
