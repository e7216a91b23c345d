//! The finite-element mesh: stations along the line shared by both wires, and the numbering of
//! the degrees of freedom.
//!
//! Both wires have a node at every station, so a dropper joins two nodes at the same station.
//! Degrees of freedom are numbered station by station (contact wire w, θ, then messenger wire
//! w, θ), which keeps the half bandwidth of every matrix at 7.

use crate::model::{Anchoring, Line};

/// A dropper's place in the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropperSite {
    /// Span index.
    pub span: usize,
    /// Dropper index within the span.
    pub index: usize,
    /// Station of the dropper.
    pub station: usize,
}

/// Kind of degree of freedom at a station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dof {
    /// Contact-wire vertical displacement.
    ContactW = 0,
    /// Contact-wire rotation.
    ContactRot = 1,
    /// Messenger-wire vertical displacement.
    MessengerW = 2,
    /// Messenger-wire rotation.
    MessengerRot = 3,
}

/// Stations and the numbering of free degrees of freedom.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Station positions along the line, increasing \[m\].
    pub x_m: Vec<f64>,
    /// Station of each support (span boundary), first to last.
    pub support_stations: Vec<usize>,
    /// Station of the middle of each span.
    pub midspan_stations: Vec<usize>,
    /// Every dropper of the line, in order of position.
    pub droppers: Vec<DropperSite>,
    /// Free-DOF index for each station × [`Dof`], `None` where constrained.
    dof: Vec<[Option<usize>; 4]>,
    /// Number of free degrees of freedom.
    pub dof_count: usize,
}

/// Most stations a mesh may have: 4 million DOFs, some gigabytes once factorised. The
/// reference line has 2 281 stations at the default 0.25 m.
pub const MAX_STATIONS: usize = 1_000_000;

impl Mesh {
    /// Upper bound of the stations [`Mesh::new`] makes for `line`, computed without
    /// building it: the elements along the line plus a key station at every support,
    /// dropper and mid-span.
    pub fn station_bound(line: &Line) -> f64 {
        let keys = line.span_count() * (line.dropper_positions_m.len() + 2) + 1;
        line.length_m() / line.element_length_m + 2.0 * keys as f64
    }

    /// Checks that the mesh of `line` stays within [`MAX_STATIONS`].
    ///
    /// # Errors
    /// [`FemError::TooLarge`] with the line length and the element length.
    pub fn check_size(line: &Line) -> Result<(), super::FemError> {
        let bound = Self::station_bound(line);
        if bound.is_finite() && bound <= MAX_STATIONS as f64 {
            return Ok(());
        }
        Err(super::FemError::TooLarge(format!(
            "{:.3e} stations ({:.1} m of line in elements of at most {} m) against at most \
             {MAX_STATIONS}: lengthen `mesh.target_element_length_m` or shorten the line",
            bound,
            line.length_m(),
            line.element_length_m
        )))
    }

    /// Builds the mesh of `line`: stations at every support, dropper and mid-span, and elements
    /// no longer than the line's target element length between them.
    pub fn new(line: &Line) -> Mesh {
        let supports = line.support_positions_m();
        let mut keys: Vec<f64> = supports.clone();
        for (s, len) in line.span_lengths_m.iter().enumerate() {
            let x0 = supports[s];
            keys.push(x0 + 0.5 * len);
            for p in &line.dropper_positions_m {
                keys.push(x0 + p);
            }
        }
        keys.sort_by(f64::total_cmp);
        keys.dedup_by(|a, b| (*a - *b).abs() < 1e-9);

        let mut x_m = Vec::new();
        for w in keys.windows(2) {
            let gap = w[1] - w[0];
            let n = (gap / line.element_length_m - 1e-9).ceil().max(1.0) as usize;
            for k in 0..n {
                x_m.push(w[0] + gap * k as f64 / n as f64);
            }
        }
        x_m.push(*keys.last().unwrap_or(&0.0));

        let station_at = |x: f64| -> usize {
            match x_m.binary_search_by(|probe| probe.total_cmp(&x)) {
                Ok(i) => i,
                Err(i) => {
                    if i == 0 {
                        0
                    } else if i >= x_m.len() || (x - x_m[i - 1]).abs() < (x_m[i] - x).abs() {
                        i - 1
                    } else {
                        i
                    }
                }
            }
        };
        let support_stations: Vec<usize> = supports.iter().map(|&x| station_at(x)).collect();
        let midspan_stations = line
            .span_lengths_m
            .iter()
            .enumerate()
            .map(|(s, l)| station_at(supports[s] + 0.5 * l))
            .collect();
        let mut droppers = Vec::new();
        for s in 0..line.span_count() {
            for (i, p) in line.dropper_positions_m.iter().enumerate() {
                droppers.push(DropperSite {
                    span: s,
                    index: i,
                    station: station_at(supports[s] + p),
                });
            }
        }

        let n_st = x_m.len();
        let mut dof = vec![[None; 4]; n_st];
        let mut next = 0;
        let first = 0;
        let last = n_st - 1;
        for (st, d) in dof.iter_mut().enumerate() {
            let end = st == first || st == last;
            for (k, slot) in d.iter_mut().enumerate() {
                let is_w = k % 2 == 0;
                let fixed = end && (is_w || line.anchoring == Anchoring::Clamped);
                if !fixed {
                    *slot = Some(next);
                    next += 1;
                }
            }
        }
        Mesh {
            x_m,
            support_stations,
            midspan_stations,
            droppers,
            dof,
            dof_count: next,
        }
    }

    /// Number of stations.
    pub fn station_count(&self) -> usize {
        self.x_m.len()
    }

    /// Free-DOF index of `kind` at `station`, `None` if constrained.
    pub fn dof(&self, station: usize, kind: Dof) -> Option<usize> {
        self.dof[station][kind as usize]
    }

    /// The four DOFs (w₁, θ₁, w₂, θ₂) of the element between `station` and `station + 1` on
    /// the contact wire (`contact = true`) or the messenger.
    pub fn element_dofs(&self, station: usize, contact: bool) -> [Option<usize>; 4] {
        let (w, r) = if contact {
            (Dof::ContactW, Dof::ContactRot)
        } else {
            (Dof::MessengerW, Dof::MessengerRot)
        };
        [
            self.dof(station, w),
            self.dof(station, r),
            self.dof(station + 1, w),
            self.dof(station + 1, r),
        ]
    }

    /// Element (station index `e`, element spans stations e..e+1) containing `x_m`, and the
    /// local coordinate ξ ∈ [0, 1]. Positions outside the line are clamped to its ends.
    pub fn locate(&self, x_m: f64) -> (usize, f64) {
        let n = self.x_m.len();
        let e = match self.x_m.binary_search_by(|p| p.total_cmp(&x_m)) {
            Ok(i) => i.min(n - 2),
            Err(0) => 0,
            Err(i) => (i - 1).min(n - 2),
        };
        let h = self.x_m[e + 1] - self.x_m[e];
        let xi = ((x_m - self.x_m[e]) / h).clamp(0.0, 1.0);
        (e, xi)
    }

    /// Element length of element `e` \[m\].
    pub fn element_length_m(&self, e: usize) -> f64 {
        self.x_m[e + 1] - self.x_m[e]
    }
}
