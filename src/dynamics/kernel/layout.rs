//! The compact contact layout and the locality order of the balls.
//!
//! # Ball order
//! [`locality_order`] renumbers the balls once, when the solver is built: by horizontal strip one
//! HCP row pitch (`√3·R_min`) high, then by `x`, so a contact's two balls are at most about one
//! strip apart in memory. Every lattice this crate builds is already in this order (its ids are
//! row-major from the bottom left), so for those the order is the identity; a model that arrives
//! in any other order is put into it. Ids in every output stay the model's.
//!
//! # Contacts
//! Each contact `(i, j)` is kept once, by its lower internal id `i`, in **chunks** of
//! [`CHUNK`] = 8 consecutive balls. A chunk's contacts form **blocks** of 8 lanes: block `s` holds
//! the `s`-th contact (by increasing `j`) of each of the chunk's balls; a ball with fewer contacts
//! leaves its lane empty (a *pad*). The layout is the same whatever the SIMD width (a 4-lane path
//! takes a block in two halves), which is what fixes the order of every addition. Per lane: the
//! other ball `j` (`u32`), a law index (`u32`), the shear force (the only force state: the normal
//! force is total-form, `k_n·gap`) and the model's contact index; per block: the bonded and
//! present lanes as bit masks, and flags telling the force pass when it may load the `j` side as
//! one contiguous vector, scatter without conflicts, or broadcast one law.

use crate::dynamics::Contact;

/// Balls per chunk and lanes per block (independent of the SIMD width).
pub(crate) const CHUNK: usize = 8;
/// Block flag: all 8 lanes present and `j_l = j_0 + l`.
pub(crate) const CONTIGUOUS: u8 = 1;
/// Block flag: the present lanes' `j` are pairwise distinct.
pub(crate) const DISTINCT: u8 = 2;
/// Block flag: the present lanes share one law ([`Block::law`]).
pub(crate) const UNIFORM: u8 = 4;

/// One block of 8 lanes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Block {
    /// `j` of lane 0 (for [`CONTIGUOUS`] blocks).
    pub j0: u32,
    /// The law of every lane (for [`UNIFORM`] blocks).
    pub law: u32,
    /// Lanes that hold a contact.
    pub present: u8,
    /// Lanes whose bond is intact.
    pub bonded: u8,
    /// [`CONTIGUOUS`], [`DISTINCT`], [`UNIFORM`].
    pub flags: u8,
}

/// Contacts in chunked blocks (see the [module docs](self)).
#[derive(Debug, Clone, Default)]
pub(crate) struct Layout {
    /// Balls.
    pub n: usize,
    /// Blocks of chunk `c`: `chunk_blocks[c]..chunk_blocks[c + 1]`.
    pub chunk_blocks: Vec<u32>,
    /// Block metadata.
    pub blocks: Vec<Block>,
    /// Per lane: the other ball (a pad lane holds its own ball, a valid index).
    pub j: Vec<u32>,
    /// Per lane: law index.
    pub law: Vec<u32>,
    /// Per lane: shear force, N.
    pub fs_n: Vec<f64>,
    /// Per lane: index into the model's contacts, `u32::MAX` for one formed during the run.
    pub origin: Vec<u32>,
    /// Contacts (present lanes).
    pub count: usize,
    /// Laws: every lane's law index is below this (checked when the layout is built).
    pub laws: usize,
    /// Scratch of the build (the first contact of each ball).
    start: Vec<usize>,
}

impl Layout {
    /// Lay out `contacts` (internal ids, `i < j`, sorted by `(i, j)`, law indices below `laws`)
    /// for `n` balls. Panics if an id or a law is out of range or the list is not sorted (the
    /// solver's invariant, not user input).
    #[cfg(test)]
    pub(crate) fn build(n: usize, laws: usize, contacts: &[Contact]) -> Self {
        let mut lay = Layout::default();
        lay.rebuild(n, laws, contacts);
        lay
    }

    /// [`Layout::build`] into `self`, reusing its allocations (a contact search rebuilds the
    /// layout; fresh arrays would cost page faults every time).
    pub(crate) fn rebuild(&mut self, n: usize, laws: usize, contacts: &[Contact]) {
        let mut start = std::mem::take(&mut self.start);
        start.clear();
        start.resize(n + 1, 0);
        for (k, c) in contacts.iter().enumerate() {
            assert!(c.i < c.j && (c.j as usize) < n, "contact {k} ({}, {}) out of range", c.i, c.j);
            assert!((c.law as usize) < laws, "contact {k}: law {} out of range", c.law);
            if k > 0 {
                let p = &contacts[k - 1];
                assert!((p.i, p.j) < (c.i, c.j), "contacts not sorted at {k}");
            }
            start[c.i as usize + 1] += 1;
        }
        for b in 0..n {
            start[b + 1] += start[b];
        }
        let nchunks = n.div_ceil(CHUNK);
        let lay = self;
        (lay.n, lay.count, lay.laws) = (n, contacts.len(), laws);
        for v in [&mut lay.chunk_blocks, &mut lay.j, &mut lay.law, &mut lay.origin] {
            v.clear();
        }
        lay.blocks.clear();
        lay.fs_n.clear();
        lay.chunk_blocks.reserve(nchunks + 1);
        lay.chunk_blocks.push(0);
        for c in 0..nchunks {
            let b0 = c * CHUNK;
            let live = CHUNK.min(n - b0);
            let degree = |l: usize| start[b0 + l + 1] - start[b0 + l];
            let slots = (0..live).map(degree).max().unwrap_or(0);
            for s in 0..slots {
                let mut block = Block { j0: 0, law: 0, present: 0, bonded: 0, flags: 0 };
                let (mut laws, mut nlaw) = ([0u32; CHUNK], 0);
                for l in 0..CHUNK {
                    if l < live && s < degree(l) {
                        let ct = &contacts[start[b0 + l] + s];
                        block.present |= 1 << l;
                        if ct.state.bonded {
                            block.bonded |= 1 << l;
                        }
                        lay.j.push(ct.j);
                        lay.law.push(ct.law);
                        lay.fs_n.push(ct.state.fs_n);
                        lay.origin.push(ct.origin);
                        laws[nlaw] = ct.law;
                        nlaw += 1;
                    } else {
                        lay.j.push((b0 + l.min(live - 1)) as u32);
                        lay.law.push(0);
                        lay.fs_n.push(0.0);
                        lay.origin.push(u32::MAX);
                    }
                }
                let lane0 = lay.j.len() - CHUNK;
                let js = &lay.j[lane0..];
                let present = |l: usize| block.present >> l & 1 != 0;
                if block.present == 0xff && (0..CHUNK).all(|l| js[l] == js[0] + l as u32) {
                    block.flags |= CONTIGUOUS;
                    block.j0 = js[0];
                }
                if (0..CHUNK).all(|a| !present(a) || (a + 1..CHUNK).all(|b| !present(b) || js[a] != js[b])) {
                    block.flags |= DISTINCT;
                }
                let laws = &laws[..nlaw];
                if laws.iter().all(|&w| w == laws[0]) {
                    block.flags |= UNIFORM;
                    block.law = laws[0];
                    // pad lanes get the block's law too, so a gather and a broadcast agree
                    for l in 0..CHUNK {
                        lay.law[lane0 + l] = laws[0];
                    }
                }
                lay.blocks.push(block);
            }
            lay.chunk_blocks.push(lay.blocks.len() as u32);
        }
        lay.start = start;
    }

    /// Every contact in canonical order (sorted by `(i, j)`, internal ids): `f(i, j, lane)`.
    pub(crate) fn for_each(&self, mut f: impl FnMut(u32, u32, usize)) {
        for c in 0..self.chunk_blocks.len().saturating_sub(1) {
            let (first, last) = (self.chunk_blocks[c] as usize, self.chunk_blocks[c + 1] as usize);
            for l in 0..CHUNK {
                for blk in first..last {
                    if self.blocks[blk].present >> l & 1 != 0 {
                        let lane = blk * CHUNK + l;
                        f((c * CHUNK + l) as u32, self.j[lane], lane);
                    }
                }
            }
        }
    }

    /// Is the bond of `lane` intact?
    pub(crate) fn bonded(&self, lane: usize) -> bool {
        self.blocks[lane / CHUNK].bonded >> (lane % CHUNK) & 1 != 0
    }

    /// Lanes allocated (contacts plus pads).
    pub(crate) fn lanes(&self) -> usize {
        self.blocks.len() * CHUNK
    }

    /// Resident bytes of the layout.
    pub(crate) fn bytes(&self) -> usize {
        self.chunk_blocks.len() * 4 + self.blocks.len() * std::mem::size_of::<Block>() + self.lanes() * (4 + 4 + 8 + 4)
    }

    /// Bytes the force pass reads and writes per step: block metadata, the shear force read and
    /// written, `j` of the blocks that are gathered, the law index of the blocks with mixed laws.
    pub(crate) fn bytes_per_step(&self) -> usize {
        let mut b = self.chunk_blocks.len() * 4;
        for blk in &self.blocks {
            b += std::mem::size_of::<Block>() + 2 * CHUNK * 8;
            if blk.flags & CONTIGUOUS == 0 {
                b += CHUNK * 4;
            }
            if blk.flags & UNIFORM == 0 {
                b += CHUNK * 4;
            }
        }
        b
    }
}

/// The locality order: internal id → model id (see the [module docs](self)). Sorted by strip
/// `⌊(y − y_min)/(√3·R_min) + ½⌋`, then `x`, then the model id; deterministic.
pub(crate) fn locality_order(x_m: &[f64], y_m: &[f64], radius_m: &[f64]) -> Vec<u32> {
    let n = x_m.len();
    let rmin = radius_m.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let ymin = y_m.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let pitch = 3f64.sqrt() * rmin;
    let strip: Vec<i64> = y_m.iter().map(|&y| ((y - ymin) / pitch + 0.5).floor() as i64).collect();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_by(|&a, &b| {
        let (a, b) = (a as usize, b as usize);
        strip[a].cmp(&strip[b]).then(x_m[a].total_cmp(&x_m[b])).then(a.cmp(&b))
    });
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactState;
    use crate::lattice::{BoxLattice, LatticeKind};

    fn contact(i: u32, j: u32, law: u32, bonded: bool) -> Contact {
        Contact { i, j, law, origin: i * 100 + j, state: ContactState { fn_n: 0.0, fs_n: (i + j) as f64, bonded } }
    }

    #[test]
    fn lattice_order_is_the_identity() {
        for kind in [LatticeKind::Hcp, LatticeKind::Scc] {
            let l = BoxLattice::new(kind, 13, 7, 0.01).unwrap();
            let r = vec![0.01; l.len()];
            let order = locality_order(&l.x_m, &l.y_m, &r);
            assert!(order.iter().enumerate().all(|(k, &o)| o as usize == k), "{kind:?}");
        }
    }

    #[test]
    fn layout_round_trips_in_canonical_order() {
        // 11 balls: chunk 0 full, chunk 1 has 3 balls; ball 2 has three contacts, ball 9 one
        let cs = vec![
            contact(0, 1, 0, true),
            contact(0, 5, 0, true),
            contact(1, 2, 1, false),
            contact(2, 3, 0, true),
            contact(2, 8, 0, true),
            contact(2, 10, 0, false),
            contact(7, 8, 0, true),
            contact(9, 10, 1, true),
        ];
        let lay = Layout::build(11, 2, &cs);
        assert_eq!(lay.count, cs.len());
        assert_eq!(lay.chunk_blocks, vec![0, 3, 4]);
        let mut back = Vec::new();
        lay.for_each(|i, j, lane| {
            back.push(Contact {
                i,
                j,
                law: lay.law[lane],
                origin: lay.origin[lane],
                state: ContactState { fn_n: 0.0, fs_n: lay.fs_n[lane], bonded: lay.bonded(lane) },
            })
        });
        assert_eq!(back, cs);
        // block 0 of chunk 0: lanes 0, 1, 2, 7 present with j = 1, 2, 3, 8: not contiguous
        assert_eq!(lay.blocks[0].present, 0b1000_0111);
        assert_eq!(lay.blocks[0].flags & CONTIGUOUS, 0);
        assert_ne!(lay.blocks[0].flags & DISTINCT, 0);
        // mixed laws in block 0 (ball 1's contact has law 1)
        assert_eq!(lay.blocks[0].flags & UNIFORM, 0);
        // block 2 of chunk 0: only ball 2's third contact
        assert_eq!(lay.blocks[2].present, 0b0000_0100);
    }

    #[test]
    fn contiguous_and_conflicting_blocks_are_flagged() {
        let mut cs: Vec<Contact> = (0..8).map(|i| contact(i, i + 8, 0, true)).collect();
        let lay = Layout::build(16, 1, &cs);
        assert_eq!(lay.blocks[0].flags, CONTIGUOUS | DISTINCT | UNIFORM);
        assert_eq!(lay.blocks[0].j0, 8);
        cs[1].j = 8; // balls 0 and 1 both touch 8 in slot 0
        cs.sort_by_key(|c| (c.i, c.j));
        let lay = Layout::build(16, 1, &cs);
        assert_eq!(lay.blocks[0].flags, UNIFORM);
    }
}
