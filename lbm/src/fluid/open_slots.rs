//! Where the open boundaries' populations live: the pre-collision slot of
//! every population of every open-boundary node and of its inward
//! neighbour, for both parities of the time step, kept while the
//! [`Fluid::geometry_label`] stays the same.
//!
//! The non-equilibrium extrapolation ([`Fluid::apply_open_boundaries`])
//! reads the neighbour's $Q$ populations and writes the node's $Q$ at every
//! step. Found through [`Fluid::pre_collision_slot`], each costs a
//! wrap-around per axis and a cell-kind test; read from this table, one
//! load. A link across a solid cell is flagged instead of stored: its
//! bounce-back term carries the wall's velocity of the step, so it is
//! resolved then, exactly as before. Same bits as the search.

use super::Fluid;
use crate::lattice::Q;
use crate::real::Storage;

/// The slots of one cell's populations at one parity.
#[derive(Debug, Clone, Copy)]
pub(super) struct CellSlots {
    /// Index of population `i` in the populations.
    pub slot: [u32; Q],
    /// Bit `i` set: population `i` comes from (goes to) across a solid
    /// cell; its slot and wall term are found at the step.
    pub walls: u32,
}

/// [`CellSlots`] of the open-boundary nodes, in the order of the
/// boundaries and of their nodes: `nodes[parity][side][k]`, side 0 the
/// boundary node, side 1 its inward neighbour. A step reads one parity's
/// side 1 in node order, then writes through its side 0: each pass streams
/// through one contiguous array (a table interleaved node by node had each
/// pass touch a quarter of every node's record, and its loads waited on
/// memory).
#[derive(Debug, Clone, Default)]
pub(super) struct OpenSlots {
    label: Option<u64>,
    pub nodes: [[Vec<CellSlots>; 2]; 2],
}

#[cfg(test)]
impl OpenSlots {
    /// Number of open-boundary nodes in the table.
    pub fn len(&self) -> usize {
        self.nodes[0][0].len()
    }
}

impl<T: Storage> Fluid<T> {
    /// Builds the table for the current geometry if the label changed;
    /// false if a slot index does not fit in 32 bits (then the caller
    /// searches).
    pub(super) fn refresh_open_slots(&mut self) -> bool {
        if Q * self.n > u32::MAX as usize {
            return false;
        }
        if self.open_slots.label != Some(self.geometry_label) {
            let cell = |c: usize, odd: bool| {
                let ijk = self.cell_ijk(c);
                let mut s = CellSlots {
                    slot: [0; Q],
                    walls: 0,
                };
                for i in 0..Q {
                    let (slot, solid) = self.link_slot(c, ijk, i, odd);
                    s.slot[i] = slot as u32;
                    if solid.is_some() {
                        s.walls |= 1 << i;
                    }
                }
                s
            };
            let nodes = [false, true].map(|odd| {
                [0, 1].map(|side| {
                    self.open
                        .iter()
                        .flat_map(|b| b.nodes.iter())
                        .map(|&(b, f)| cell(if side == 0 { b } else { f }, odd))
                        .collect()
                })
            });
            self.open_slots = OpenSlots {
                label: Some(self.geometry_label),
                nodes,
            };
        }
        true
    }

    /// The pre-collision populations of cell `c` through its slots (the
    /// bits of [`Fluid::populations`]).
    pub(super) fn populations_through(&self, c: usize, s: &CellSlots) -> [f64; Q] {
        let mut f = [0.0; Q];
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = if s.walls & (1 << i) == 0 {
                // + 0.0 as in the search's read, which adds a zero wall term
                self.pops[s.slot[i] as usize].to_f64() + 0.0
            } else {
                let (slot, corr) = self.pre_collision_slot(c, self.cell_ijk(c), i);
                self.pops[slot].to_f64() + corr
            };
        }
        f
    }

    /// Sets the pre-collision populations of cell `c` through its slots
    /// (the bits of [`Fluid::set_populations`]).
    pub(super) fn set_populations_through(&mut self, c: usize, s: &CellSlots, f: &[f64; Q]) {
        for (i, fi) in f.iter().enumerate() {
            if s.walls & (1 << i) == 0 {
                self.pops[s.slot[i] as usize] = T::from_f64(*fi);
            } else {
                let (slot, corr) = self.pre_collision_slot(c, self.cell_ijk(c), i);
                self.pops[slot] = T::from_f64(fi - corr);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::boundary::Face;
    use crate::lattice::Q;
    use crate::{Fluid, FluidConfig, Operator};

    /// A channel with a pressure inlet and outlet between walls that move
    /// (so that a link across them carries a wall term), after `steps`.
    fn channel(steps: u64) -> Fluid<f32> {
        let mut cfg = FluidConfig::lattice([12, 8, 6], 0.02, Operator::RecursiveRegularized);
        cfg.periodic = [false, false, true];
        cfg.force_field = true;
        let mut f = Fluid::<f32>::new(&cfg).unwrap();
        f.close_non_periodic_faces();
        f.add_pressure_boundary(Face::XMin, 0.002).unwrap();
        f.add_velocity_boundary(Face::XMax, |_| [0.0; 3]).unwrap();
        f.initialise(|_| (1.0, [0.0; 3]));
        f.set_wall_velocity(0, [0.0, 0.0, 1e-4]).unwrap();
        f.run(steps).unwrap();
        f
    }

    /// The table against the link-by-link search, at the fluid's parity:
    /// the same slot for every link that does not cross a solid cell, a
    /// wall flag for every one that does, and the same populations read.
    fn check_table(f: &mut Fluid<f32>) -> usize {
        assert!(f.refresh_open_slots());
        let parity = usize::from(!f.time_step.is_multiple_of(2));
        let mut walls = 0;
        let cells: Vec<(usize, usize)> = f.open.iter().flat_map(|b| b.nodes.clone()).collect();
        assert_eq!(cells.len(), f.open_slots.len());
        for (k, &(b, inward)) in cells.iter().enumerate() {
            for (side, c) in [b, inward].into_iter().enumerate() {
                let s = f.open_slots.nodes[parity][side][k];
                let ijk = f.cell_ijk(c);
                for i in 0..Q {
                    let (slot, corr) = f.pre_collision_slot(c, ijk, i);
                    let solid = f.link_slot(c, ijk, i, parity == 1).1.is_some();
                    assert_eq!(s.walls & (1 << i) != 0, solid, "cell {c} link {i}");
                    if solid {
                        walls += 1;
                    } else {
                        assert_eq!((s.slot[i] as usize, corr), (slot, 0.0), "cell {c} link {i}");
                    }
                }
                let (a, b) = (f.populations_through(c, &s), f.populations(c));
                assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "cell {c}");
            }
        }
        walls
    }

    #[test]
    fn the_slot_table_gives_the_searched_slots_at_both_parities() {
        for steps in [4, 5] {
            let mut f = channel(steps);
            let walls = check_table(&mut f);
            // the odd parity reads across the side walls, the even one never
            assert_eq!(walls > 0, steps % 2 == 1, "after {steps} steps: {walls}");
        }
    }

    #[test]
    fn the_slot_table_follows_a_change_of_cell_kinds() {
        let mut f = channel(5);
        let before = check_table(&mut f);
        // a solid cell next to the inlet's inward neighbours: new wall links
        f.set_solid([2, 4, 3], 0).unwrap();
        f.run(2).unwrap();
        let after = check_table(&mut f);
        assert!(after > before, "{before} -> {after}");
    }
}
