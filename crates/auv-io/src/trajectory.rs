//! The open-loop trajectory CSV: header `t,x,y,z,phi,theta,psi,u,v,w,p,q,r`, one row per
//! sample, every state printed in the shortest form that reads back to the same f64, so the
//! integration error and not the formatting limits agreement with a reference.

use std::io::{self, Write};

/// Column names of the trajectory CSV.
pub const HEADER: &str = "t,x,y,z,phi,theta,psi,u,v,w,p,q,r";

/// The header of a torpedo AUV's trajectory: the actuators' states after the 6-DOF state.
pub const TORPEDO_HEADER: &str = "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,delta_r,delta_s,n_rpm";

/// Writes one row `t, eta, nu`. `t_s` is rounded to 1 ns so `0.1 + 0.2` prints as `0.3`.
pub fn write_row<W: Write + ?Sized, const N: usize>(
    out: &mut W,
    t_s: f64,
    x: &nalgebra::SVector<f64, N>,
) -> io::Result<()> {
    let t = (t_s * 1e9).round() / 1e9;
    write!(out, "{t}")?;
    for v in x.iter() {
        // `{:e}` is the shortest round-trip representation; -0 prints as 0.
        let v = if *v == 0.0 { 0.0 } else { *v };
        write!(out, ",{v:e}")?;
    }
    out.write_all(b"\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use auv_core::Vector12;

    #[test]
    fn rows_read_back_exactly() {
        let x = Vector12::from_fn(|i, _| {
            (i as f64 + 0.1) * 1.234567890123e-3 * if i % 2 == 0 { 1.0 } else { -1.0 }
        });
        let mut buf = Vec::new();
        write_row(&mut buf, 0.1 + 0.2, &x).unwrap();
        let line = String::from_utf8(buf).unwrap();
        let fields: Vec<f64> = line.trim().split(',').map(|f| f.parse().unwrap()).collect();
        assert_eq!(fields[0], 0.3);
        for i in 0..12 {
            assert_eq!(fields[i + 1], x[i]);
        }
    }
}
