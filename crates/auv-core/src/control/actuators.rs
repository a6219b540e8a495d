//! What every kind of actuator shares: commands as a fixed-size vector, and a memo for values
//! kept across the evaluations of one battery solve (see `crate::sim::kind`).

use nalgebra::SVector;
use std::cell::Cell;

/// The most actuators a kind may have (commands are a fixed-size vector: no allocation).
pub const MAX_ACTUATORS: usize = 8;

/// Actuator commands (thruster forces in N for thrusters; a kind documents its own), unused
/// entries zero.
pub type Commands = SVector<f64, MAX_ACTUATORS>;

/// Values a kind may keep across the evaluations of one battery solve (the current at a few
/// nearby voltages for the same commands), by a key of its choosing. Allocation-free.
#[derive(Debug, Default)]
pub struct Memo {
    kept: [Cell<Option<(usize, Commands)>>; 2],
}

impl Memo {
    /// The values kept under `key`, or `compute()` kept under it (in place of the older).
    pub fn get_or(&self, key: usize, compute: impl FnOnce() -> Commands) -> Commands {
        for k in &self.kept {
            if let Some((i, v)) = k.get() {
                if i == key {
                    return v;
                }
            }
        }
        let v = compute();
        let old = self.kept[0].replace(Some((key, v)));
        self.kept[1].set(old);
        v
    }
}
