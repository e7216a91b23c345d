//! The entries of the interface system between a contact row and a slack dropper, from
//! products per station that are cached while the pantograph is near.
//!
//! The entry of dropper d with the contact row of pantograph p is r_d·(b₁q∘r_p) (and
//! r_d·(b₁z∘r_p), or b₁v, for the dropper's row of the system), plus the residual
//! flexibility R(p, d). Both are linear in the contact row, r_p = Σₖ wₖ φₖ over the four DOF
//! rows of the element under the head (Hermite weights w): so each entry is Σₖ wₖ times the
//! product of the dropper's scaled row (r_d∘b₁q, r_d∘b₁z) with the DOF row φₖ, and that
//! product depends on the station only, not on where in the element the head is.
//!
//! A pass over the modes per slack dropper and pantograph every step (four products over
//! four arrays) becomes four products over the two scaled rows and the two DOF rows of a
//! station, computed when the head reaches the station and kept, two stations per dropper
//! and pantograph, for as long as the head is on an element of that station: at 320 km/h,
//! 0.5 ms and 0.25 m elements a station serves some eleven steps. The values are a function
//! of the dropper and the station alone, computed in a fixed order, so they are the same bit
//! for bit whether they come from the cache or are computed again (a replay starting from any
//! state of the cache gives the same run).
//!
//! The entry's value is that of the separate pass up to rounding: the sum is associated per
//! DOF row first (`tests`: within a rigorous bound of it).

use super::ModalStepper;
use crate::modal::kernels::scaled_products2x2;
use crate::modal::residual::{InterfaceVector, NONE};

/// A station's products with one dropper: (r∘b₁q)·φ_w, (r∘b₁q)·φ_θ, (r∘b₁d)·φ_w,
/// (r∘b₁d)·φ_θ, R(w, d), R(θ, d), where b₁d is b₁z (droppers sharing one c/k) or b₁v.
pub(super) type StationProducts = [f64; 6];

/// The products of one station, or none (`station == usize::MAX`).
#[derive(Debug, Clone, Copy)]
pub(super) struct CachedStation {
    station: usize,
    products: StationProducts,
}

impl Default for CachedStation {
    fn default() -> Self {
        Self {
            station: usize::MAX,
            products: [0.0; 6],
        }
    }
}

/// Per pantograph and dropper, the products of the two stations of the element last asked
/// for.
#[derive(Debug, Clone, Default)]
pub(super) struct EntryCache {
    /// `pantographs × droppers` pairs of cached stations.
    slots: Vec<[CachedStation; 2]>,
    /// Stations computed (both products and residual), for the counters.
    computed: usize,
}

impl EntryCache {
    /// The cache for `pantographs` and `droppers`, empty.
    pub(super) fn new(pantographs: usize, droppers: usize) -> Self {
        Self {
            slots: vec![[CachedStation::default(); 2]; pantographs * droppers],
            computed: 0,
        }
    }

    /// Stations whose products were computed since the start.
    pub(super) fn computed(&self) -> usize {
        self.computed
    }
}

impl ModalStepper<'_> {
    /// The products of `station` with dropper `d` (computed, not cached).
    #[inline(always)]
    pub(super) fn station_products(&self, d: usize, station: usize) -> StationProducts {
        let m = self.model.mode_count();
        let r = &self.model.dropper_row(d)[..m];
        let b1d = if self.b1z.is_empty() {
            &self.b1v[..m]
        } else {
            &self.b1z[..m]
        };
        let (w, t) = (self.model.cw_w_row(station), self.model.cw_rot_row(station));
        let [qw, qt, yw, yt] = scaled_products2x2(r, &self.b1q[..m], b1d, w, t);
        let res = &self.model.residual;
        let index = res.index.get(station).copied().unwrap_or([NONE; 3]);
        let vd = &self.dropper_vecs[d];
        let single = |i: u32| InterfaceVector::new([i, NONE, NONE, NONE], [1.0, 0.0, 0.0, 0.0]);
        let rw = res.between(&single(index[0]), vd);
        let rt = res.between(&single(index[1]), vd);
        [qw, qt, yw, yt, rw, rt]
    }

    /// The products of the element `e`'s two stations with dropper `d` for pantograph `p`,
    /// from the cache where it holds them.
    #[inline(always)]
    pub(super) fn element_products(
        &mut self,
        p: usize,
        d: usize,
        e: usize,
    ) -> (StationProducts, StationProducts) {
        let i = p * self.model.droppers.len() + d;
        let a = self.cached_products(i, d, e, e + 1);
        let b = self.cached_products(i, d, e + 1, e);
        (a, b)
    }

    /// The products of `station` with dropper `d` from cache slot `i`, computed into the entry
    /// that does not hold `keep` (the element's other station) when the slot lacks them.
    #[inline(always)]
    fn cached_products(
        &mut self,
        i: usize,
        d: usize,
        station: usize,
        keep: usize,
    ) -> StationProducts {
        let slot = self.entries.slots[i];
        if let Some(c) = slot.iter().find(|c| c.station == station) {
            return c.products;
        }
        let products = self.station_products(d, station);
        let victim = usize::from(slot[0].station == keep);
        self.entries.slots[i][victim] = CachedStation { station, products };
        self.entries.computed += 1;
        products
    }
}
